"""GitLab Code Quality: a JSON array of issues, the report a merge request widget shows.

GitLab matches issues between the base and the head pipeline by `fingerprint`, so it must
stay put when lines move: it is linter/fingerprint.py's, the one baselines and SARIF use.
"""

from __future__ import annotations

import json
from typing import Iterable, TextIO

from ..fingerprint import fingerprints
from ..runner import FileResult
from .paths import relative

# Code Quality's scale is info, minor, major, critical, blocker. A trig smell costs speed and a
# little accuracy; it is not a bug.
SEVERITY = "minor"


def issues(results: Iterable[FileResult]) -> list[dict[str, object]]:
    items: list[dict[str, object]] = []
    for result in results:
        if not result.findings:
            continue
        path = relative(result.path)
        for f, fingerprint in zip(result.findings, fingerprints(path, result.source, result.findings)):
            items.append({
                "type": "issue",
                "check_name": f.code,
                "description": f"{f.code}: {f.message}",
                "categories": ["Performance"],
                "severity": SEVERITY,
                "fingerprint": fingerprint,
                "location": {"path": path, "lines": {"begin": f.location.row, "end": f.end_location.row}},
            })
    return items


def write(results: Iterable[FileResult], out: TextIO) -> None:
    json.dump(issues(results), out, indent=2, ensure_ascii=False)
    out.write("\n")
