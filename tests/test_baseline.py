"""`--write-baseline FILE` and `--baseline FILE`: record today's findings, report only new ones.

Findings match by fingerprint (code, path, the finding's line and its non-blank neighbours,
whitespace ignored, an occurrence index for identical contexts), so the tests edit code around old
findings, move them down, copy them, and check what comes back. One test works on a real git
history: the baseline is committed, the code changes on a branch, and the baseline still holds.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from tools import notrig_command, require_tool

HEAD = "#include <math.h>\n"
OLD_A = "float a(float x)\n{\n    return cosf(acosf(x));\n}\n"
OLD_B = "float b(float x)\n{\n    float s = sinf(acosf(x));\n    return s * 2;\n}\n"
NEW = "float c(float y)\n{\n    return tanf(atanf(y)) + 1;\n}\n"


def notrig(cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run([*notrig_command(), "check", "--no-cache", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc


def reported(cwd: Path, *args: str) -> list[tuple[str, int, str]]:
    proc = notrig(cwd, "--output-format", "json", *args)
    assert proc.returncode in (0, 1), proc.stderr
    return sorted((Path(d["filename"]).name, d["location"]["row"], d["code"]) for d in json.loads(proc.stdout))


@pytest.fixture
def project(tmp_path: Path) -> Path:
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "old.c").write_text(HEAD + OLD_A + "\n" + OLD_B)
    (tmp_path / "src" / "also.c").write_text(HEAD + OLD_A)
    proc = notrig(tmp_path, "--write-baseline", "notrig-baseline.json")
    assert proc.returncode == 0, proc.stderr
    assert "wrote 3 findings to notrig-baseline.json" in proc.stderr
    assert proc.stdout == ""
    return tmp_path


def test_baseline_file_is_documented_json_sorted_and_stable(project: Path) -> None:
    path = project / "notrig-baseline.json"
    first = path.read_bytes()
    data = json.loads(first)
    assert data["notrig-baseline"] == 1
    entries = data["findings"]
    assert [(e["path"], e["code"]) for e in entries] == [("src/also.c", "NT101"), ("src/old.c", "NT101"),
                                                         ("src/old.c", "NT102")]
    assert all(set(e) == {"path", "code", "fingerprint", "message"} for e in entries)
    assert entries == sorted(entries, key=lambda e: (e["path"], e["code"], e["fingerprint"]))
    assert not any(key in e for e in entries for key in ("line", "row", "location"))  # no line numbers to churn
    # Code moving down rewrites the same file, byte for byte.
    (project / "src" / "old.c").write_text(HEAD + "\n\n/* moved */\n" + OLD_A + "\n" + OLD_B)
    assert notrig(project, "--write-baseline", "notrig-baseline.json").returncode == 0
    assert path.read_bytes() == first


def test_baselined_findings_are_not_reported(project: Path) -> None:
    proc = notrig(project, "--baseline", "notrig-baseline.json")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "All checks passed!" in proc.stdout
    assert len(reported(project)) == 3  # without the baseline they are all there


def test_edits_above_and_reindenting_do_not_bring_findings_back(project: Path) -> None:
    moved = HEAD + "#define SCALE 2\nstatic int counter;\n\n" + OLD_A.replace("    ", "\t") + "\n\n" + OLD_B
    (project / "src" / "old.c").write_text(moved)
    assert reported(project, "--baseline", "notrig-baseline.json") == []


def test_new_findings_are_reported(project: Path) -> None:
    (project / "src" / "old.c").write_text(HEAD + OLD_A + "\n" + NEW + "\n" + OLD_B)
    (project / "src" / "fresh.c").write_text(HEAD + OLD_A)  # the same smell in a new file is new
    assert reported(project, "--baseline", "notrig-baseline.json") == [("fresh.c", 4, "NT101"), ("old.c", 9, "NT101")]


def test_a_changed_finding_line_is_new(project: Path) -> None:
    (project / "src" / "old.c").write_text(HEAD + OLD_A.replace("acosf(x)", "acosf(x * 0.5f)") + "\n" + OLD_B)
    assert reported(project, "--baseline", "notrig-baseline.json") == [("old.c", 4, "NT101")]


def test_a_copy_of_an_old_finding_is_new(project: Path) -> None:
    # The same function twice: the same line between the same neighbours ("{" and "}"), told
    # apart by the occurrence index; one of the two is new.
    (project / "src" / "also.c").write_text(HEAD + OLD_A + OLD_A.replace("float a(", "float a2("))
    assert len(reported(project, "--baseline", "notrig-baseline.json")) == 1


def test_fixed_findings_leave_the_rest_matched(project: Path) -> None:
    (project / "src" / "old.c").write_text(HEAD + OLD_B)
    assert reported(project, "--baseline", "notrig-baseline.json") == []


def test_paths_are_relative_to_the_baseline_file(project: Path) -> None:
    (project / "src" / "old.c").write_text(HEAD + OLD_A + "\n" + NEW + "\n" + OLD_B)
    assert reported(project / "src", "--baseline", "../notrig-baseline.json", ".") == [("old.c", 9, "NT101")]
    assert reported(Path("/"), "--baseline", str(project / "notrig-baseline.json"), str(project)) == \
        [("old.c", 9, "NT101")]


def test_baseline_filters_every_output_format(project: Path) -> None:
    (project / "src" / "old.c").write_text(HEAD + OLD_A + "\n" + NEW + "\n" + OLD_B)
    proc = notrig(project, "--output-format", "sarif", "--baseline", "notrig-baseline.json")
    results = json.loads(proc.stdout)["runs"][0]["results"]
    assert [r["ruleId"] for r in results] == ["NT101"]
    assert results[0]["locations"][0]["physicalLocation"]["region"]["startLine"] == 9


@pytest.mark.parametrize("content, message", [
    (None, "cannot read baseline"),
    ("{not json", "is not valid JSON"),
    ('{"findings": []}', "is not a notrig baseline"),
    ('{"notrig-baseline": 1, "findings": [{"path": "a.c"}]}', "must be a list of objects with a `fingerprint`"),
])
def test_a_bad_baseline_is_an_error(tmp_path: Path, content: str | None, message: str) -> None:
    (tmp_path / "a.c").write_text(HEAD + OLD_A)
    if content is not None:
        (tmp_path / "base.json").write_text(content)
    proc = notrig(tmp_path, "--baseline", "base.json")
    assert proc.returncode == 2
    assert message in proc.stderr and proc.stdout == ""


def test_unwritable_baseline_is_an_error(tmp_path: Path) -> None:
    (tmp_path / "a.c").write_text(HEAD + OLD_A)
    proc = notrig(tmp_path, "--write-baseline", "no-such-dir/base.json")
    assert proc.returncode == 2 and "cannot write baseline" in proc.stderr


def git(cwd: Path, *args: str) -> str:
    env = {**os.environ, "GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@example.com",
           "GIT_COMMITTER_NAME": "t", "GIT_COMMITTER_EMAIL": "t@example.com"}
    return subprocess.run(["git", *args], cwd=cwd, env=env, check=True, capture_output=True, text=True).stdout


def test_baseline_across_a_git_history_and_with_diff_base(project: Path) -> None:
    require_tool("git")
    git(project, "init", "-q")
    git(project, "add", "-A")
    git(project, "commit", "-q", "-m", "adopt notrig with a baseline")
    git(project, "checkout", "-q", "-b", "feature")
    (project / "src" / "old.c").write_text(HEAD + "/* refactored above */\n" + OLD_A + "\n" + NEW + "\n" + OLD_B)
    git(project, "commit", "-q", "-am", "a new smell among old ones")
    assert reported(project, "--baseline", "notrig-baseline.json") == [("old.c", 10, "NT101")]
    # The branch's diff holds the comment line and the new function: the baseline hides nothing
    # more, and the two filters agree.
    assert reported(project, "--diff-base", "main" if "main" in git(project, "branch") else "master") == \
        [("old.c", 10, "NT101")]


def test_readme_baseline_example_has_the_written_shape(project: Path) -> None:
    from tools import REPO

    readme = (REPO / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Baselines\n", 1)[1].split("\n## ", 1)[0]
    example = json.loads(section.split("```json\n", 1)[1].split("```", 1)[0])
    written = json.loads((project / "notrig-baseline.json").read_text())
    assert set(example) == set(written) and example["notrig-baseline"] == written["notrig-baseline"]
    assert set(example["findings"][0]) == set(written["findings"][0])
