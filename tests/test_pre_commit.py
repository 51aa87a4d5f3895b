"""The pre-commit hooks in .pre-commit-hooks.yaml, run by the real pre-commit.

pre-commit builds the hook's environment the way a user's `repo:` entry does (a venv with this
repository pip-installed into it: the slow part, 10 to 60 seconds), then runs the hook in a
throwaway project. The hook repository is a snapshot of this checkout committed in a temporary
repository, so the tests see uncommitted work during development and the plain HEAD in CI's
clean clone alike.

`pre-commit try-repo` is what a hook author runs, and one test uses it; but it keeps its store in
a fresh temporary folder every time, so it builds the environment on every call. The other tests
name the snapshot in a `.pre-commit-config.yaml` and run `pre-commit run` with one
PRE_COMMIT_HOME for the module: one more build, then reuse.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from notrig.linter.languages import EXTENSIONS
from tools import REPO, missing, require_tool

HOOKS = REPO / ".pre-commit-hooks.yaml"
SMELLY = "#include <math.h>\nfloat f(float x) { return cos(acos(x)); }\n"
FIXED = "#include <math.h>\nfloat f(float x) { return x; }\n"
CLEAN = "#include <math.h>\nfloat f(float x) { return cos(x); }\n"


def git(*args: str, cwd: Path) -> str:
    env = {**os.environ, "GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@example.com",
           "GIT_COMMITTER_NAME": "t", "GIT_COMMITTER_EMAIL": "t@example.com"}
    return subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True, text=True, env=env).stdout


def pre_commit_executable() -> str:
    beside = Path(sys.executable).parent / "pre-commit"
    return str(beside) if beside.is_file() else require_tool("pre-commit")


@pytest.fixture(scope="module")
def hook_repo(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """This checkout's tracked and untracked-but-not-ignored files, committed in a new repo."""
    require_tool("git")
    snapshot = tmp_path_factory.mktemp("notrig-snapshot")
    listed = git("ls-files", "-z", "--cached", "--others", "--exclude-standard", cwd=REPO)
    for rel in filter(None, listed.split("\0")):
        source = REPO / rel
        if source.is_file():  # a file deleted but not yet staged is listed too
            target = snapshot / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)
    git("init", "-q", cwd=snapshot)
    git("add", "-A", cwd=snapshot)
    git("commit", "-q", "-m", "snapshot", cwd=snapshot)
    return snapshot


@pytest.fixture(scope="module")
def pre_commit_home(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("pre-commit-home")


def project(tmp_path: Path, name: str, text: str) -> Path:
    """A git repository holding one staged source file (try-repo runs on the repo's files)."""
    root = tmp_path / "project"
    root.mkdir()
    git("init", "-q", cwd=root)
    (root / name).write_text(text)
    git("add", name, cwd=root)
    return root


def pre_commit(args: list[str], home: Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PRE_COMMIT_HOME": str(home), "PRE_COMMIT_COLOR": "never"}
    env.pop("VIRTUAL_ENV", None)
    proc = subprocess.run([pre_commit_executable(), *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=600)
    output = proc.stdout + proc.stderr
    if "Could not find a version" in output or "No matching distribution" in output:
        missing("pre-commit could not pip-install notrig's dependencies (no package index reachable)")
    return proc


def try_repo(hook_repo: Path, home: Path, hook: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return pre_commit(["try-repo", str(hook_repo), hook, "--all-files"], home, cwd)


def run_hook(hook_repo: Path, home: Path, hook: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """`pre-commit run` with the hook from a config, as a user's repository has it."""
    rev = git("rev-parse", "HEAD", cwd=hook_repo).strip()
    config = cwd.parent / "pre-commit-config.yaml"  # outside the project: pre-commit checks only its files
    config.write_text(yaml.safe_dump({"repos": [{"repo": str(hook_repo), "rev": rev, "hooks": [{"id": hook}]}]}))
    return pre_commit(["run", "--config", str(config), "--all-files"], home, cwd)


def test_try_repo_check_hook_fails_on_a_smell_and_prints_it(hook_repo: Path, pre_commit_home: Path,
                                                            tmp_path: Path) -> None:
    root = project(tmp_path, "smelly.c", SMELLY)
    proc = try_repo(hook_repo, pre_commit_home, "notrig", root)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "smelly.c:2:27: NT101" in proc.stdout, proc.stdout
    assert (root / "smelly.c").read_text() == SMELLY  # the check hook writes nothing


def test_check_hook_passes_a_clean_file(hook_repo: Path, pre_commit_home: Path, tmp_path: Path) -> None:
    root = project(tmp_path, "clean.frag", CLEAN.replace("#include <math.h>\n", "#version 450\n"))
    proc = run_hook(hook_repo, pre_commit_home, "notrig", root)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert re.search(r"^notrig\.+Passed$", proc.stdout, flags=re.M), proc.stdout


def test_check_hook_selects_glsl_by_extension(hook_repo: Path, pre_commit_home: Path, tmp_path: Path) -> None:
    root = project(tmp_path, "shade.frag", "#version 450\nfloat f(float x) { return cos(acos(x)); }\n")
    proc = run_hook(hook_repo, pre_commit_home, "notrig", root)
    assert proc.returncode == 1 and "shade.frag:2:27: NT101" in proc.stdout, proc.stdout + proc.stderr


def test_fix_hook_rewrites_the_file(hook_repo: Path, pre_commit_home: Path, tmp_path: Path) -> None:
    root = project(tmp_path, "smelly.c", SMELLY)
    proc = run_hook(hook_repo, pre_commit_home, "notrig-fix", root)
    # pre-commit fails a hook that changed files, so the user sees and stages the fix.
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "files were modified by this hook" in proc.stdout
    assert (root / "smelly.c").read_text() == FIXED


def test_hooks_select_every_extension_and_only_those() -> None:
    hooks = {h["id"]: h for h in yaml.safe_load(HOOKS.read_text(encoding="utf-8"))}
    assert set(hooks) == {"notrig", "notrig-fix"}
    assert hooks["notrig-fix"]["entry"].split() == [*hooks["notrig"]["entry"].split()[:2], "--fix",
                                                    *hooks["notrig"]["entry"].split()[2:]]
    for hook in hooks.values():
        assert hook["language"] == "python"
        files = re.compile(hook["files"])
        misses = [ext for ext in EXTENSIONS if not files.search(f"src/name{ext}") or
                  not files.search(f"src/NAME{ext.upper()}")]
        assert not misses, f"{hook['id']} misses {misses}"
        for other in ("setup.py", "notes.md", "Program.cs", "main.c.orig", "shader.hlsl.bak", "c"):
            assert not files.search(other), other
