"""How the CI-facing formats name files: relative to the working directory, forward slashes.

Code-scanning services resolve paths against the checkout, which is where CI runs notrig; an
absolute path from the runner's disk would point nowhere on their side.
"""

from __future__ import annotations

import os
from pathlib import Path, PurePath
from urllib.parse import quote


def relative(path: str, cwd: str | None = None) -> str:
    """`path` relative to `cwd` (default: the working directory), with forward slashes.

    A file outside the working directory keeps a `../` path rather than an absolute one, and
    one on another drive (Windows) keeps its absolute path, the only name it has."""
    base = cwd or os.getcwd()
    try:
        rel = os.path.relpath(os.path.abspath(path), base)
    except ValueError:
        return Path(os.path.abspath(path)).as_posix()
    return PurePath(rel).as_posix()


def uri(path: str, cwd: str | None = None) -> str:
    """A relative URI reference for `path` (SARIF's artifactLocation.uri): percent-encoded."""
    return quote(relative(path, cwd), safe="/")


def directory_uri(cwd: str | None = None) -> str:
    """The working directory as a file URI ending in a slash (SARIF's %SRCROOT%)."""
    return Path(cwd or os.getcwd()).resolve().as_uri().rstrip("/") + "/"
