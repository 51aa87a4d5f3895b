"""Human output: ruff's full format (source line and caret) and its concise one-liners."""

from __future__ import annotations

from typing import Iterable, TextIO

from ..fixes import Applicability
from ..rule import Finding, LineIndex
from ..runner import FileResult


def _marker(finding: Finding, unsafe_fixes: bool) -> str:
    fix = finding.fix
    return "[*] " if fix is not None and fix.edits and fix.applicability.applies(unsafe_fixes) else ""


def concise(results: Iterable[FileResult], out: TextIO, unsafe_fixes: bool) -> None:
    for result in results:
        for f in result.findings:
            out.write(f"{result.path}:{f.location.row}:{f.location.column}: {f.code} "
                      f"{_marker(f, result.unsafe_fixes)}{f.message}\n")


def full(results: Iterable[FileResult], out: TextIO, unsafe_fixes: bool) -> None:
    for result in results:
        if not result.findings:
            continue
        lines = LineIndex(result.source)
        for f in result.findings:
            out.write(f"{result.path}:{f.location.row}:{f.location.column}: {f.code} "
                      f"{_marker(f, result.unsafe_fixes)}{f.message}\n")
            row = f.location.row
            gutter = " " * len(str(row))
            raw_line = lines.line(row).decode("utf-8", "replace")
            if row == 1:  # columns do not count a BOM (LineIndex skips it); nor should the display
                raw_line = raw_line.removeprefix("\ufeff")
            line = raw_line.expandtabs(4)
            # Caret under the reported columns (tabs expanded the same way as the line).
            start = len(raw_line[: f.location.column - 1].expandtabs(4))
            end_col = f.end_location.column if f.end_location.row == row else len(raw_line) + 1
            width = max(1, len(raw_line[: end_col - 1].expandtabs(4)) - start)
            out.write(f"{gutter} |\n{row} | {line}\n{gutter} | {' ' * start}{'^' * width} {f.code}\n{gutter} |\n")
            if f.fix is not None:
                level = f.fix.applicability
                note = {
                    Applicability.SAFE: "safe fix",
                    Applicability.UNSAFE: "unsafe fix: " + f.fix.reason if f.fix.reason else "unsafe fix",
                    Applicability.DISPLAY_ONLY: "suggestion, not applied: " + f.fix.reason if f.fix.reason else "suggestion, not applied",
                }[level]
                out.write(f"{gutter} = help: {f.fix.message} ({note})\n")
            out.write("\n")
