"""Baselines: adopt notrig on an old codebase by recording today's findings and reporting only
new ones.

A baseline file is JSON (documented in the README):

    {"notrig-baseline": 1,
     "findings": [{"path": "src/a.c", "code": "NT101", "fingerprint": "…", "message": "…"}, …]}

sorted by path, code and fingerprint, so rewriting it for the same findings changes nothing and
its diffs review well. Paths are relative to the baseline file's folder, so a check run from
elsewhere matches. Findings match by linter/fingerprint.py's fingerprint (code, path, the
finding's line and neighbours, an occurrence index), never by line number: code added above an
old finding does not bring it back, while a new copy of an old smell is a new finding. The
message is only for the reader.
"""

from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass
from pathlib import Path, PurePath
from typing import Iterable, Sequence

from .fingerprint import fingerprints
from .runner import FileResult

FORMAT_VERSION = 1


class BaselineError(Exception):
    pass


@dataclass(frozen=True, order=True)
class Entry:
    path: str
    code: str
    fingerprint: str
    message: str


def _key_path(path: str, folder: Path) -> str:
    """`path` relative to the baseline's folder, forward slashes."""
    try:
        return PurePath(os.path.relpath(os.path.abspath(path), folder)).as_posix()
    except ValueError:  # another drive
        return Path(os.path.abspath(path)).as_posix()


def _folder(baseline: Path) -> Path:
    return Path(os.path.abspath(baseline)).parent


def _entries(result: FileResult, folder: Path) -> list[Entry]:
    path = _key_path(result.path, folder)
    return [Entry(path, f.code, fp, f.message)
            for f, fp in zip(result.findings, fingerprints(path, result.source, result.findings))]


def write(baseline: Path, results: Iterable[FileResult]) -> int:
    """Record every finding of `results` in `baseline`; returns how many."""
    folder = _folder(baseline)
    entries = sorted(e for r in results if r.findings for e in _entries(r, folder))
    data = {"notrig-baseline": FORMAT_VERSION, "findings": [dataclasses.asdict(e) for e in entries]}
    text = json.dumps(data, indent=2, ensure_ascii=False) + "\n"
    try:
        baseline.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise BaselineError(f"cannot write baseline {baseline}: {exc.strerror or exc}") from exc
    return len(entries)


def load(baseline: Path) -> frozenset[str]:
    """The fingerprints a baseline file records."""
    try:
        data = json.loads(baseline.read_text(encoding="utf-8"))
    except OSError as exc:
        raise BaselineError(f"cannot read baseline {baseline}: {exc.strerror or exc}") from exc
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise BaselineError(f"baseline {baseline} is not valid JSON: {exc}") from exc
    if not isinstance(data, dict) or data.get("notrig-baseline") != FORMAT_VERSION:
        raise BaselineError(f"baseline {baseline} is not a notrig baseline (version {FORMAT_VERSION}); "
                            "write one with --write-baseline")
    findings = data.get("findings")
    if not isinstance(findings, list) or not all(
            isinstance(e, dict) and isinstance(e.get("fingerprint"), str) for e in findings):
        raise BaselineError(f"baseline {baseline}: `findings` must be a list of objects with a `fingerprint`")
    return frozenset(e["fingerprint"] for e in findings)


def without_baselined(results: Sequence[FileResult], baseline: Path,
                      known: frozenset[str]) -> tuple[list[FileResult], int]:
    """`results` less the findings `known` (from `load`) records; and how many were dropped."""
    folder = _folder(baseline)
    kept: list[FileResult] = []
    dropped = 0
    for r in results:
        if not r.findings:
            kept.append(r)
            continue
        path = _key_path(r.path, folder)
        findings = [f for f, fp in zip(r.findings, fingerprints(path, r.source, r.findings)) if fp not in known]
        dropped += len(r.findings) - len(findings)
        kept.append(dataclasses.replace(r, findings=findings))
    return kept, dropped
