"""Every fixture is checked by the installed `notrig`: findings exactly where the annotations
say, and `--fix --unsafe-fixes` produces the `.fixed` file beside it, byte for byte.

Each fixture is checked with the rules on by default plus the rule it is named after
(verify.execute.fixture_selection: nt403.c turns on NT403, which is off by default).
Annotations are comments on the line of a finding: `// expect: NT101` (several codes comma
separated) and `// ok: NT101` for near misses that must stay quiet. Lines without `expect`
must have no finding at all. (The `.fixed` files are compiled by test_compile_fixtures.py.)
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from collections import defaultdict
from pathlib import Path

import pytest

from notrig.linter.languages import language_for_path
from tools import FIXTURES, notrig_command
from verify.execute import fixture_selection

ANNOTATION = re.compile(r"\b(expect|ok):\s*(NT\d+(?:\s*,\s*NT\d+)*)")
SOURCES = sorted(p for p in FIXTURES.rglob("*") if p.is_file() and language_for_path(p) is not None)


def annotations(path: Path) -> tuple[dict[int, set[str]], dict[int, set[str]]]:
    expect: dict[int, set[str]] = defaultdict(set)
    ok: dict[int, set[str]] = defaultdict(set)
    for row, line in enumerate(path.read_text(encoding="utf-8", errors="surrogateescape").splitlines(), 1):
        for kind, codes in ANNOTATION.findall(line):
            target = expect if kind == "expect" else ok
            target[row].update(c.strip() for c in codes.split(","))
    return expect, ok


def run_notrig(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*notrig_command(), *args], capture_output=True, text=True, cwd=cwd, timeout=120)


def test_fixtures_exist() -> None:
    assert len(SOURCES) >= 30, SOURCES


@pytest.mark.parametrize("source", SOURCES, ids=lambda p: str(p.relative_to(FIXTURES)))
def test_findings_match_annotations(source: Path) -> None:
    proc = run_notrig("check", *fixture_selection(source), "--no-cache", "--output-format", "json", str(source))
    assert proc.returncode in (0, 1), proc.stderr
    assert "Traceback" not in proc.stderr
    found: dict[int, set[str]] = defaultdict(set)
    for item in json.loads(proc.stdout):
        found[item["location"]["row"]].add(item["code"])
    expect, ok = annotations(source)
    assert proc.returncode == (1 if expect else 0)
    missing = {row: codes - found[row] for row, codes in expect.items() if codes - found[row]}
    unexpected = {row: codes - expect[row] for row, codes in found.items() if codes - expect[row]}
    quiet_broken = {row: codes & found[row] for row, codes in ok.items() if codes & found[row]}
    assert not missing, f"expected findings not reported (row: codes): {missing}"
    assert not unexpected, f"findings without an `expect` annotation (row: codes): {unexpected}"
    assert not quiet_broken, f"findings on `ok` lines: {quiet_broken}"


@pytest.mark.parametrize("source", SOURCES, ids=lambda p: str(p.relative_to(FIXTURES)))
def test_fix_matches_fixed_file(source: Path, tmp_path: Path) -> None:
    expected = source.with_name(source.name + ".fixed")
    assert expected.is_file(), f"missing {expected.name} (scripts/update-fixtures writes it)"
    work = tmp_path / source.name
    shutil.copyfile(source, work)
    proc = run_notrig("check", *fixture_selection(source), "--no-cache", "--fix", "--unsafe-fixes", "--exit-zero", str(work))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr
    assert work.read_bytes() == expected.read_bytes(), f"{source.name}: --fix output differs from {expected.name}"
    # A second --fix changes nothing.
    again = run_notrig("check", *fixture_selection(source), "--no-cache", "--fix", "--unsafe-fixes", "--exit-zero", str(work))
    assert again.returncode == 0
    assert work.read_bytes() == expected.read_bytes(), "a second --fix changed the file"
