"""`--diff-base REV`: only findings on lines changed since REV, in real git repositories.

Changed means added or modified in the working tree against REV (staged or not), plus every line
of an untracked file git does not ignore; deleted lines, unchanged lines of modified files,
ignored files and pure renames report nothing.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from notrig.linter.gitdiff import parse_diff, unquote
from tools import notrig_command, require_tool

OLD = "#include <math.h>\nfloat old(float x)\n{\n    return cosf(acosf(x));\n}\n"
NEW_FUNCTION = "\nfloat added(float y)\n{\n    return sinf(asinf(y));\n}\n"


def git(cwd: Path, *args: str) -> str:
    env = {**os.environ, "GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@example.com",
           "GIT_COMMITTER_NAME": "t", "GIT_COMMITTER_EMAIL": "t@example.com"}
    return subprocess.run(["git", *args], cwd=cwd, env=env, check=True, capture_output=True, text=True).stdout


def notrig(cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run([*notrig_command(), "check", "--no-cache", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc


def found(proc: subprocess.CompletedProcess[str], root: Path) -> list[tuple[str, int, str]]:
    assert proc.returncode in (0, 1), proc.stderr
    return sorted((Path(d["filename"]).resolve().relative_to(root.resolve()).as_posix(), d["location"]["row"],
                   d["code"]) for d in json.loads(proc.stdout))


@pytest.fixture
def repo(tmp_path: Path) -> Path:
    require_tool("git")
    root = tmp_path / "repo"
    root.mkdir()
    git(root, "init", "-q")
    (root / "src").mkdir()
    (root / "src" / "old.c").write_text(OLD)
    (root / "src" / "other.c").write_text(OLD.replace("old(", "other("))
    (root / ".gitignore").write_text("build/\n")
    git(root, "add", "-A")
    git(root, "commit", "-q", "-m", "old code with old smells")
    return root


def test_reports_changed_lines_and_new_files_only(repo: Path) -> None:
    (repo / "src" / "old.c").write_text(OLD + NEW_FUNCTION)  # line 9 is new, line 4 is old
    (repo / "src" / "untracked.c").write_text(OLD)  # a new file: every line is new
    (repo / "build").mkdir()
    (repo / "build" / "ignored.c").write_text(OLD)  # ignored by git: not part of the change
    assert found(notrig(repo, "--output-format", "json", "src", "build"), repo) == [
        ("build/ignored.c", 4, "NT101"), ("src/old.c", 4, "NT101"), ("src/old.c", 9, "NT101"),
        ("src/other.c", 4, "NT101"), ("src/untracked.c", 4, "NT101")]
    proc = notrig(repo, "--output-format", "json", "--diff-base", "HEAD", "src", "build")
    assert found(proc, repo) == [("src/old.c", 9, "NT101"), ("src/untracked.c", 4, "NT101")]
    assert proc.returncode == 1


def test_nothing_changed_near_a_finding_exits_clean(repo: Path) -> None:
    (repo / "src" / "old.c").write_text(OLD.replace("float old", "static float old"))
    proc = notrig(repo, "--diff-base", "HEAD")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "All checks passed!" in proc.stdout


def test_staged_changes_and_commits_since_the_base_count(repo: Path) -> None:
    base = git(repo, "rev-parse", "HEAD").strip()
    (repo / "src" / "old.c").write_text(OLD + NEW_FUNCTION)
    git(repo, "add", "src/old.c")
    git(repo, "commit", "-q", "-m", "a new smell")
    (repo / "src" / "other.c").write_text(OLD.replace("old(", "other(") + NEW_FUNCTION)
    git(repo, "add", "src/other.c")  # staged, not committed
    proc = notrig(repo, "--output-format", "json", "--diff-base", base)
    assert found(proc, repo) == [("src/old.c", 9, "NT101"), ("src/other.c", 9, "NT101")]
    # Against HEAD, the committed change is no longer new.
    assert found(notrig(repo, "--output-format", "json", "--diff-base", "HEAD"), repo) == [("src/other.c", 9, "NT101")]


def test_modified_line_is_reported_and_deleted_lines_are_not(repo: Path) -> None:
    (repo / "src" / "old.c").write_text(OLD.replace("acosf(x)", "acosf(x + 0)"))
    (repo / "src" / "other.c").write_text(OLD.replace("old(", "other(").replace("{\n", ""))  # a deletion above
    proc = notrig(repo, "--output-format", "json", "--diff-base", "HEAD")
    assert found(proc, repo) == [("src/old.c", 4, "NT101")]


def test_a_pure_rename_reports_nothing_a_renamed_edit_its_lines(repo: Path) -> None:
    git(repo, "mv", "src/old.c", "src/renamed.c")
    assert found(notrig(repo, "--output-format", "json", "--diff-base", "HEAD"), repo) == []
    (repo / "src" / "renamed.c").write_text(OLD + NEW_FUNCTION)
    assert found(notrig(repo, "--output-format", "json", "--diff-base", "HEAD"), repo) == [("src/renamed.c", 9, "NT101")]


def test_odd_file_names(repo: Path) -> None:
    names = ["sub dir/spa ce.c", "sub dir/ümlaut.c", 'sub dir/q"uote.c', "sub dir/tab\there.c"]
    (repo / "sub dir").mkdir()
    for name in names:
        (repo / name).write_text(OLD)
    git(repo, "add", "-A")
    git(repo, "commit", "-q", "-m", "odd names")
    for name in names:
        (repo / name).write_text(OLD + NEW_FUNCTION)
    proc = notrig(repo, "--output-format", "json", "--diff-base", "HEAD", "sub dir")
    assert found(proc, repo) == sorted((name, 9, "NT101") for name in names)


def test_run_from_a_subdirectory_with_github_annotations(repo: Path) -> None:
    (repo / "src" / "old.c").write_text(OLD + NEW_FUNCTION)
    proc = notrig(repo / "src", "--output-format", "github", "--diff-base", "HEAD~0")
    assert proc.returncode == 1, proc.stderr
    assert proc.stdout.splitlines() == [
        "::warning file=old.c,line=9,col=12,endLine=9,endColumn=26,title=NT101::"
        "Inverse-trig round trip: `sinf(asinf(y))` is just `y`"]


def test_not_a_git_repository_is_an_error(tmp_path: Path) -> None:
    require_tool("git")
    (tmp_path / "a.c").write_text(OLD)
    env_dir = tmp_path / "outside"
    env_dir.mkdir()
    (env_dir / "a.c").write_text(OLD)
    proc = subprocess.run([*notrig_command(), "check", "--diff-base", "HEAD", "."], cwd=env_dir, capture_output=True,
                          text=True, timeout=120, env={**os.environ, "GIT_CEILING_DIRECTORIES": str(tmp_path)})
    assert proc.returncode == 2
    assert "not inside a git work tree" in proc.stderr and "Traceback" not in proc.stderr
    assert proc.stdout == ""


def test_unknown_revision_is_an_error(repo: Path) -> None:
    proc = notrig(repo, "--diff-base", "no-such-branch")
    assert proc.returncode == 2
    assert "unknown revision 'no-such-branch'" in proc.stderr
    proc = notrig(repo, "--diff-base=--output")  # an option-like name is a name, not an option to git
    assert proc.returncode == 2 and "unknown revision" in proc.stderr


def test_parse_diff_reads_hunks_and_quoted_names() -> None:
    diff = (
        "diff --git a/x.c b/x.c\n--- a/x.c\n+++ b/x.c\n@@ -3 +3 @@\n-a\n+b\n@@ -10,0 +11,2 @@\n+c\n+d\n"
        "@@ -20,2 +22,0 @@\n-e\n-f\n"
        'diff --git "a/q\\"t.c" "b/q\\"t.c"\n--- "a/q\\"t.c"\n+++ "b/q\\"t.c"\n@@ -1 +1 @@\n-x\n+y\n'
        "diff --git a/gone.c b/gone.c\n--- a/gone.c\n+++ /dev/null\n@@ -1 +0,0 @@\n-z\n"
    )
    assert parse_diff(diff) == {"x.c": {3, 11, 12}, 'q"t.c': {1}}
    assert unquote('"b/\\303\\274\\tx"') == "b/ü\tx"
