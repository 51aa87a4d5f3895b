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


# A longer source line is shown cut around the finding: a minified 1 MB line with thousands of
# findings would otherwise print gigabytes.
MAX_SHOWN = 240
_CONTEXT = 80


def _window(line: str, column: int, end_column: int) -> tuple[str, int, int]:
    """The part of `line` to show, and the 1-based columns of the finding in it."""
    if len(line) <= MAX_SHOWN:
        return line, column, end_column
    first = max(0, column - 1 - _CONTEXT)
    last = min(len(line), first + MAX_SHOWN)
    left = "…" if first > 0 else ""
    shown = left + line[first:last] + ("…" if last < len(line) else "")
    shift = first - len(left)
    return shown, column - shift, min(end_column - shift, len(shown) + 1)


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
            end_col = f.end_location.column if f.end_location.row == row else len(raw_line) + 1
            raw_line, column, end_col = _window(raw_line, f.location.column, end_col)
            line = raw_line.expandtabs(4)
            # Caret under the reported columns (tabs expanded the same way as the line).
            start = len(raw_line[: column - 1].expandtabs(4))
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
