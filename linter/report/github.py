"""GitHub Actions workflow commands: one `::warning …::message` line per finding, which the
runner turns into an annotation on the file and line of the pull request.

Escaping follows the runner's rules (actions/toolkit's command.ts): in the message `%`, CR and
LF are percent-encoded; in a property value `:` and `,` are too, since they delimit properties.
GitHub places columns only on a single-line annotation, so a finding that spans lines gets
`line`/`endLine` and no columns. A file notrig could not read or write is an `::error`.
"""

from __future__ import annotations

from typing import Iterable, TextIO

from ..rule import Finding
from ..runner import FileResult
from .paths import relative


def escape_data(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def escape_property(text: str) -> str:
    return escape_data(text).replace(":", "%3A").replace(",", "%2C")


def command(path: str, f: Finding) -> str:
    props = [("file", path), ("line", str(f.location.row))]
    if f.location.row == f.end_location.row:
        props.append(("col", str(f.location.column)))
    props.append(("endLine", str(f.end_location.row)))
    if f.location.row == f.end_location.row:
        props.append(("endColumn", str(f.end_location.column)))
    props.append(("title", f.code))
    joined = ",".join(f"{key}={escape_property(value)}" for key, value in props)
    return f"::warning {joined}::{escape_data(f.message)}"


def write(results: Iterable[FileResult], out: TextIO) -> None:
    for result in results:
        path = relative(result.path)
        if result.error:  # a file that could not be read or written must not pass silently
            out.write(f"::error file={escape_property(path)},title=notrig::{escape_data(result.error)}\n")
        for f in result.findings:
            out.write(command(path, f) + "\n")
