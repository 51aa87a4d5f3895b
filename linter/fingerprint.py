"""Fingerprints of findings that survive edits elsewhere in the file.

A baseline, SARIF's partialFingerprints and GitLab's fingerprint all need to say "this is the
same finding as last time" after lines were added above it. So a fingerprint never contains a
line number: it hashes the rule code, the file's path, and the finding's context (its own line
and the nearest non-blank line on each side, with all whitespace removed so re-indenting or
re-wrapping spaces does not count as a change). Two findings with the same context (the same
line pasted twice) are told apart by an occurrence index, counted in file order.
"""

from __future__ import annotations

import hashlib
import re
from typing import Sequence

from .rule import Finding, LineIndex

VERSION = "v1"  # part of every hash: a change to the recipe must not match old fingerprints
_SPACE = re.compile(rb"\s+")


def normalized(line: bytes) -> bytes:
    return _SPACE.sub(b"", line)


def _neighbour(lines: LineIndex, row: int, step: int) -> bytes:
    """The nearest non-blank line from `row` in direction `step`, normalized (b"" at an end)."""
    row += step
    while 1 <= row <= len(lines.starts):
        text = normalized(lines.line(row))
        if text:
            return text
        row += step
    return b""


def context(lines: LineIndex, finding: Finding) -> bytes:
    """What identifies a finding's place: its lines and one non-blank neighbour each side."""
    first, last = finding.location.row, finding.end_location.row
    own = b"\n".join(normalized(lines.line(r)) for r in range(first, last + 1))
    return b"\n".join((_neighbour(lines, first, -1), own, _neighbour(lines, last, +1)))


def _digest(*parts: bytes) -> str:
    h = hashlib.sha256()
    for part in parts:
        h.update(len(part).to_bytes(8, "little"))  # length-prefixed: no two splits collide
        h.update(part)
    return h.hexdigest()


def fingerprints(path: str, source: bytes, findings: Sequence[Finding]) -> list[str]:
    """One fingerprint per finding, in order: sha256 hex of version, code, path, context and
    the occurrence index among the file's findings that share the first four.

    `path` is whatever the caller wants findings to be keyed on (relative, forward slashes),
    so the same tree checked from another folder gives the same fingerprints."""
    lines = LineIndex(source)
    seen: dict[str, int] = {}
    result = [""] * len(findings)
    # Occurrences count in file order, whatever order the findings came in.
    for i in sorted(range(len(findings)), key=lambda i: (findings[i].start, findings[i].end, findings[i].code)):
        f = findings[i]
        key = _digest(VERSION.encode(), f.code.encode(), path.encode("utf-8", "surrogateescape"),
                      context(lines, f))
        n = seen.get(key, 0)
        seen[key] = n + 1
        result[i] = _digest(key.encode(), str(n).encode())
    return result
