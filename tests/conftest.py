"""Shared pytest setup. Kept minimal: helpers live in tests/tools.py, imported by name."""

from __future__ import annotations

import sys
from pathlib import Path

# Tests import their helpers as `from tools import ...`; make tests/ importable whatever the
# rootdir or invocation (pytest's rootdir-relative import mode already does this, but being
# explicit keeps `python -m pytest tests/some_test.py` from another directory working too).
_TESTS = str(Path(__file__).resolve().parent)
if _TESTS not in sys.path:
    sys.path.insert(0, _TESTS)
# The verification harness (verify/) is imported as a package from the repository root.
_REPO = str(Path(__file__).resolve().parent.parent)
if _REPO not in sys.path:
    sys.path.insert(0, _REPO)
