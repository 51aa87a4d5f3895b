"""JUnit XML, the test-report format CI servers (Jenkins, GitLab, Azure, CircleCI) display.

One <testsuite> per file with findings and one failing <testcase> per finding, as ruff does; a
clean run is one suite with one passing case, so the consumer shows "passed" instead of "no
tests".
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from typing import Iterable, TextIO

from ..runner import FileResult
from .paths import relative

# Characters XML 1.0 cannot carry at all (control characters, lone surrogates from
# undecodable source bytes): a message quoting such code must still give a document that parses.
_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _clean(text: str) -> str:
    return _NOT_XML.sub("\ufffd", text)


def document(results: Iterable[FileResult]) -> ET.Element:
    root = ET.Element("testsuites", name="notrig")
    total = 0
    for result in results:
        if not result.findings:
            continue
        path = relative(result.path)
        suite = ET.SubElement(root, "testsuite", name=_clean(path), tests=str(len(result.findings)),
                              failures=str(len(result.findings)), errors="0", skipped="0")
        for f in result.findings:
            where = f"{f.location.row}:{f.location.column}"
            case = ET.SubElement(suite, "testcase", name=f"{f.code} {f.name} ({where})", classname=_clean(path),
                                 file=_clean(path), line=str(f.location.row))
            failure = ET.SubElement(case, "failure", message=_clean(f.message), type=f.code)
            failure.text = _clean(f"{path}:{where}: {f.code} {f.message}")
        total += len(result.findings)
    if total == 0:
        suite = ET.SubElement(root, "testsuite", name="notrig", tests="1", failures="0", errors="0", skipped="0")
        ET.SubElement(suite, "testcase", name="no findings", classname="notrig")
    root.set("tests", str(max(total, 1)))
    root.set("failures", str(total))
    root.set("errors", "0")
    return root


def write(results: Iterable[FileResult], out: TextIO) -> None:
    root = document(results)
    ET.indent(root)
    out.write('<?xml version="1.0" encoding="UTF-8"?>\n')
    out.write(ET.tostring(root, encoding="unicode"))
    out.write("\n")
