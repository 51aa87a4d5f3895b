"""ruff's `json-lines`: the objects of the `json` format, one per line, for streaming tools."""

from __future__ import annotations

import json
from typing import Iterable, TextIO

from ..rule import LineIndex
from ..runner import FileResult
from .json import finding_dict


def write(results: Iterable[FileResult], out: TextIO) -> None:
    for result in results:
        if not result.findings:
            continue
        lines = LineIndex(result.source)
        for f in result.findings:
            out.write(json.dumps(finding_dict(result, f, lines), ensure_ascii=False) + "\n")
