"""SARIF 2.1.0, the format GitHub code scanning and most IDE viewers read.

One run; every known rule in `tool.driver.rules` (so a result's `ruleIndex` is stable across
runs); each result has a region in 1-based lines and character columns (`columnKind:
unicodeCodePoints`, matching notrig's own columns), a partial fingerprint from
linter/fingerprint.py, and its fix, when it has edits, as SARIF `fixes` (one replacement per
edit, all applied together). The fix's level is in `fixes[].properties.applicability`, because
SARIF has no word for "unsafe" and a viewer offers every fix it finds.
"""

from __future__ import annotations

import json
import re
from typing import Iterable, TextIO

from notrig import __version__

from ..fixes import Fix, newline_of
from ..fingerprint import fingerprints
from ..rule import LineIndex, Location, Rule
from ..runner import FileResult
from .json import rule_url
from .paths import directory_uri, relative, uri

SCHEMA_URI = "https://docs.oasis-open.org/sarif/sarif/v2.1.0/errata01/os/schemas/sarif-schema-2.1.0.json"
INFORMATION_URI = "https://github.com/notrig/notrig"
FINGERPRINT_KEY = "notrig/v1"
SRCROOT = "%SRCROOT%"


def _section(doc: str, title: str) -> str:
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", doc, flags=re.M | re.S)
    return match.group(1).strip() if match else doc.strip()


def rule_descriptor(rule: Rule) -> dict[str, object]:
    doc = rule.doc()
    what = _section(doc, "What it does")
    return {
        "id": rule.code,
        "name": rule.name,
        "shortDescription": {"text": rule.summary},
        "fullDescription": {"text": re.sub(r"\s*\n\s*", " ", what)},
        "help": {"text": doc, "markdown": doc},
        "helpUri": rule_url(rule.code, rule.name),
        "defaultConfiguration": {"level": "warning", "enabled": rule.default_enabled},
    }


def region(start: Location, end: Location) -> dict[str, int]:
    return {"startLine": start.row, "startColumn": start.column, "endLine": end.row, "endColumn": end.column}


def _artifact(path: str) -> dict[str, str]:
    return {"uri": uri(path), "uriBaseId": SRCROOT}


def sarif_fix(path: str, fix: Fix, lines: LineIndex, source: bytes) -> dict[str, object]:
    crlf = newline_of(source) == "\r\n"
    replacements = []
    for edit in fix.own_edits():
        text = edit.content.replace("\r\n", "\n").replace("\n", "\r\n") if crlf else edit.content
        replacements.append({
            "deletedRegion": region(lines.location(edit.start), lines.location(edit.end)),
            "insertedContent": {"text": text},
        })
    return {
        "description": {"text": fix.message},
        "artifactChanges": [{"artifactLocation": _artifact(path), "replacements": replacements}],
        "properties": {"applicability": fix.applicability.value},
    }


def invocation(results: list[FileResult]) -> dict[str, object]:
    """Files notrig could not read or write (errors) or skipped (warnings), as code scanning
    shows them: without them an unreadable file would look clean."""
    notes: list[dict[str, object]] = []
    for result in results:
        location = [{"physicalLocation": {"artifactLocation": _artifact(result.path)}}]
        for level, text in [*(("warning", w) for w in result.warnings),
                            *((("error", result.error),) if result.error else ())]:
            notes.append({"level": level, "message": {"text": text}, "locations": location})
    return {"executionSuccessful": not any(r.error for r in results), "toolExecutionNotifications": notes}


def document(results: Iterable[FileResult], rules: Iterable[Rule]) -> dict[str, object]:
    results = list(results)
    rules = list(rules)
    index = {rule.code: i for i, rule in enumerate(rules)}
    sarif_results: list[dict[str, object]] = []
    for result in results:
        if not result.findings:
            continue
        lines = LineIndex(result.source)
        prints = fingerprints(relative(result.path), result.source, result.findings)
        for f, fingerprint in zip(result.findings, prints):
            item: dict[str, object] = {
                "ruleId": f.code,
                "ruleIndex": index[f.code],
                "level": "warning",
                "message": {"text": f.message},
                "locations": [{"physicalLocation": {
                    "artifactLocation": _artifact(result.path),
                    "region": region(f.location, f.end_location),
                }}],
                "partialFingerprints": {FINGERPRINT_KEY: fingerprint},
            }
            if f.fix is not None and f.fix.edits:
                item["fixes"] = [sarif_fix(result.path, f.fix, lines, result.source)]
            sarif_results.append(item)
    return {
        "$schema": SCHEMA_URI,
        "version": "2.1.0",
        "runs": [{
            "tool": {"driver": {
                "name": "notrig",
                "version": __version__,
                "semanticVersion": __version__,
                "informationUri": INFORMATION_URI,
                "rules": [rule_descriptor(r) for r in rules],
            }},
            "invocations": [invocation(results)],
            "originalUriBaseIds": {SRCROOT: {"uri": directory_uri()}},
            "columnKind": "unicodeCodePoints",
            "results": sarif_results,
        }],
    }


def write(results: Iterable[FileResult], out: TextIO) -> None:
    from notrig.rules import RULES

    json.dump(document(results, RULES), out, indent=2, ensure_ascii=False)
    out.write("\n")
