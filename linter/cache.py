"""The result cache: what checking a file's bytes found, so an unchanged file is not parsed again.

An entry is keyed by a hash of everything the analysis of one file depends on: the engine (the
notrig version, the source of the engine and the rules, the grammar versions), the file's
language, the enabled rules (per-file ignores and suppression codes are already folded into
them), the path (warnings name it), and the file's bytes. A changed file, configuration or
notrig gets a new key, so nothing is ever invalidated: stale entries just stop being read.

Fix options are deliberately not in the key: the findings of a file do not depend on them (fix
levels travel with each fix). Under --fix a cached entry is used only when it has no findings,
since a file with findings has to be fixed, which the cache cannot do.

Layout under the cache directory (`.notrig_cache` in the project root by default):

    CACHEDIR.TAG, .gitignore       so backup tools and git leave the directory alone
    <version>/<kk>/<key>.clean     an empty file: nothing to report and nothing parsed (most files)
    <version>/<kk>/<key>.json      anything else: findings with their fixes, warnings

Two runs may share the directory: a JSON entry is written to a temporary file and renamed over
its name, so a reader sees all of an entry or none of it; a clean entry has no content to tear.
An entry that cannot be read or decoded is a miss, and the run rewrites it.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

from notrig import __version__

from .fixes import Applicability, DeadDeclaration, Edit, Fix
from .rule import Finding, Location

CACHE_DIR_NAME = ".notrig_cache"
FORMAT = 1  # bump when the entry layout below changes
CACHEDIR_TAG = (
    "Signature: 8a477f597d28d172789f06886806bc55\n"
    "# This file is a cache directory tag created by notrig.\n"
    "# For information about cache directory tags see https://bford.info/cachedir/\n"
)
_GRAMMARS = ("tree-sitter", "tree-sitter-c", "tree-sitter-cpp", "tree-sitter-cuda", "tree-sitter-glsl",
             "tree-sitter-hlsl")


@dataclass(frozen=True)
class CachedAnalysis:
    """What a run needs to rebuild a file's result without parsing it."""

    findings: list[Finding] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    parsed: bool = False  # the file passed the prefilter: its result carries its source

    @property
    def clean(self) -> bool:
        return not self.findings and not self.warnings and not self.parsed


@lru_cache(maxsize=1)
def engine_fingerprint() -> str:
    """A hash of the code that produces findings.

    The version alone is not enough: an editable install (every developer's) changes its rules
    without changing its version, and a stale cache would then hide their effect."""
    import notrig.linter
    import notrig.rules

    return fingerprint([Path(folder) for package in (notrig.linter, notrig.rules) for folder in package.__path__])


def fingerprint(folders: list[Path]) -> str:
    """The version, the grammar versions and every Python source under `folders`."""
    from importlib import metadata  # slow to import, and only a run with a cache needs it

    digest = hashlib.sha256(f"notrig {__version__} format {FORMAT}\n".encode())
    for name in _GRAMMARS:
        try:
            digest.update(f"{name} {metadata.version(name)}\n".encode())
        except metadata.PackageNotFoundError:
            digest.update(f"{name} ?\n".encode())
    for folder in folders:
        for path in sorted(folder.rglob("*.py")):
            digest.update(path.relative_to(folder).as_posix().encode() + b"\0")
            digest.update(path.read_bytes())
    return digest.hexdigest()


@dataclass(frozen=True)
class Cache:
    """One cache directory as a run uses it; picklable, so the worker processes get it too."""

    directory: Path
    engine: str

    @staticmethod
    def open(directory: Path) -> Cache:
        """The cache at `directory`, created with its tag files when absent; raises OSError."""
        directory.mkdir(parents=True, exist_ok=True)
        for name, text in (("CACHEDIR.TAG", CACHEDIR_TAG), (".gitignore", "# Created by notrig.\n*\n")):
            if not (directory / name).exists():
                _write_atomically(directory / name, text.encode())
        return Cache(directory, engine_fingerprint())

    def key(self, path: str, language: str, enabled: frozenset[str], raw: bytes,
            rule_options: tuple[tuple[str, object], ...] = ()) -> str:
        digest = _prefix(self.engine, language, enabled, rule_options).copy()
        # NUL ends each part: no path, language or code contains one, so no two keys' parts blur.
        digest.update(path.encode("utf-8", "surrogateescape") + b"\0")
        digest.update(raw)
        return digest.hexdigest()

    def _entry(self, key: str) -> str:
        # Strings, not Paths: this runs once per file, and Path joins cost more than the lookup.
        return f"{self.directory}{os.sep}{__version__}{os.sep}{key[:2]}{os.sep}{key}"

    def load(self, key: str) -> CachedAnalysis | None:
        """The entry for `key`, or None when there is none or it cannot be used."""
        entry = self._entry(key)
        if os.path.exists(f"{entry}.clean"):  # one stat: the common case stays cheap
            return CachedAnalysis()
        try:
            with open(f"{entry}.json", "rb") as handle:
                return _decode(json.loads(handle.read()))
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            return None  # absent, unreadable, torn by a crash, or from another layout: a miss

    def store(self, key: str, analysis: CachedAnalysis) -> None:
        """Record an entry; failing to is no error (the cache only saves time)."""
        entry = self._entry(key)
        try:
            try:
                self._write(entry, analysis)
            except FileNotFoundError:  # the entry's folder is new: make it only then, not per file
                os.makedirs(os.path.dirname(entry), exist_ok=True)
                self._write(entry, analysis)
        except OSError:
            pass

    @staticmethod
    def _write(entry: str, analysis: CachedAnalysis) -> None:
        if analysis.clean:
            # Created, not written: an empty file cannot be half there.
            os.close(os.open(f"{entry}.clean", os.O_WRONLY | os.O_CREAT, 0o644))
        else:
            _write_atomically(Path(f"{entry}.json"), json.dumps(_encode(analysis)).encode())


@lru_cache(maxsize=256)
def _prefix(engine: str, language: str, enabled: frozenset[str],
            rule_options: tuple[tuple[str, object], ...] = ()) -> Any:
    """The key's hash state after the parts shared by every file of a language and selection
    (computed once, copied per file)."""
    digest = hashlib.sha256(engine.encode() + b"\0")
    digest.update(language.encode() + b"\0" + ",".join(sorted(enabled)).encode() + b"\0")
    digest.update(repr(rule_options).encode() + b"\0")  # a rule option changes what a rule finds
    return digest


def default_directory(project_root: Path) -> Path:
    """`NOTRIG_CACHE_DIR` when set, else `.notrig_cache` in the project root."""
    configured = os.environ.get("NOTRIG_CACHE_DIR")
    return Path(configured) if configured else project_root / CACHE_DIR_NAME


def _write_atomically(path: Path, data: bytes) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


# --- entries as JSON ------------------------------------------------------------------------------
# Byte offsets, 1-based locations and texts. Texts may hold lone surrogates (from files that are
# not valid UTF-8, read with surrogateescape); json keeps them as \udcXX escapes both ways.


def _encode(analysis: CachedAnalysis) -> dict[str, Any]:
    return {"findings": [_finding(f) for f in analysis.findings], "warnings": analysis.warnings,
            "parsed": analysis.parsed}


def _finding(f: Finding) -> list[Any]:
    return [f.code, f.name, f.message, f.start, f.end, [f.location.row, f.location.column],
            [f.end_location.row, f.end_location.column], None if f.fix is None else _fix(f.fix)]


def _fix(fix: Fix) -> list[Any]:
    return [fix.applicability.value, fix.message, [_edit(e) for e in fix.edits],
            [[_edit(d.removal), [list(r) for r in d.reads]] for d in fix.dead], fix.reason]


def _edit(e: Edit) -> list[Any]:
    return [e.start, e.end, e.content]


def _decode(data: dict[str, Any]) -> CachedAnalysis:
    warnings = data["warnings"]
    if not isinstance(warnings, list) or not all(isinstance(w, str) for w in warnings):
        raise TypeError("warnings")
    return CachedAnalysis([_finding_from(f) for f in data["findings"]], warnings, bool(data["parsed"]))


def _finding_from(item: list[Any]) -> Finding:
    code, name, message, start, end, location, end_location, fix = item
    return Finding(_str(code), _str(name), _str(message), _int(start), _int(end),
                   Location(_int(location[0]), _int(location[1])),
                   Location(_int(end_location[0]), _int(end_location[1])),
                   None if fix is None else _fix_from(fix))


def _fix_from(item: list[Any]) -> Fix:
    applicability, message, edits, dead, reason = item
    return Fix(Applicability(applicability), _str(message), tuple(_edit_from(e) for e in edits),
               tuple(DeadDeclaration(_edit_from(removal), tuple((_int(a), _int(b)) for a, b in reads))
                     for removal, reads in dead),
               _str(reason))


def _edit_from(item: list[Any]) -> Edit:
    start, end, content = item
    return Edit(_int(start), _int(end), _str(content))


# A decoded entry must have the types the reports expect: a wrong one is a corrupt entry (a miss),
# not a crash in some report later on.
def _str(value: Any) -> str:
    if not isinstance(value, str):
        raise TypeError(type(value).__name__)
    return value


def _int(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(type(value).__name__)
    return value


__all__ = ["Cache", "CachedAnalysis", "CACHE_DIR_NAME", "default_directory", "engine_fingerprint"]
