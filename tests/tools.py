"""Helpers shared by tests that run external programs (compilers, the installed `notrig`).

A missing program skips its test on a developer's machine, where the tools may simply not be
installed, but fails it under CI (CI=true): CI installs every tool through scripts/install-deps,
so a missing one there is a broken setup, and a skip would let it pass silently.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path
from typing import NoReturn

import pytest

REPO = Path(__file__).resolve().parent.parent
FIXTURES = REPO / "fixtures"


def in_ci() -> bool:
    return os.environ.get("CI", "").lower() == "true"


def missing(reason: str) -> NoReturn:
    """Skip the current test, or fail it under CI, because something it needs is absent."""
    if in_ci():
        pytest.fail(f"{reason} (CI=true: a missing tool is a failure, not a skip)", pytrace=False)
    pytest.skip(reason)


def require_tool(name: str) -> str:
    """The path of executable `name` on PATH; skips (or fails under CI) when it is absent."""
    path = shutil.which(name)
    if path is None:
        missing(f"{name} not found on PATH (scripts/install-deps installs it)")
    return path


def notrig_command() -> list[str]:
    """The installed `notrig` console script, as a command prefix for subprocess.

    The script beside sys.executable comes first: it belongs to the interpreter running the
    tests (the venv's bin/), which PATH may not contain when pytest is run as .venv/bin/python.
    """
    beside = Path(sys.executable).parent / "notrig"
    if beside.is_file() and os.access(beside, os.X_OK):
        return [str(beside)]
    found = shutil.which("notrig")
    if found is None:
        missing("the notrig console script is not installed (pip install -e '.[test]')")
    return [found]
