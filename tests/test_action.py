"""The GitHub Action (action.yml) and the README's CI snippets, run as far as a machine without
GitHub allows.

The action's `run:` steps are executed here as the runner would: `${{ inputs.* }}` substituted,
`GITHUB_ACTION_PATH` pointing at a copy of this repository, the `if:` conditions evaluated,
with bash -eo pipefail, in a temporary project with a smelly file. What only GitHub can run (the
`uses:` steps: setup-python, upload-sarif) is checked for what it is given. The install step
installs notrig from the copy into a fresh virtual environment, offline: the test environment's
packages stand in for PyPI.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml

from notrig.linter.cli import build_parser
from tools import REPO, require_tool

ACTION = REPO / "action.yml"
SMELLY = "#include <math.h>\nfloat f(float x)\n{\n    return cosf(acosf(x));\n}\n"
EXPRESSION = re.compile(r"\$\{\{\s*(.*?)\s*\}\}")


def action() -> dict[str, Any]:
    return yaml.safe_load(ACTION.read_text(encoding="utf-8"))


def output_formats() -> tuple[str, ...]:
    check = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction").choices["check"]
    return tuple(next(a for a in check._actions if "--output-format" in a.option_strings).choices)


def need_format(name: str) -> None:
    # Not a missing tool: the format is code of this project, written on another branch.
    if name not in output_formats():
        pytest.skip(f"`--output-format {name}` is not in this build of notrig yet (its branch is merged separately)")


@dataclass(frozen=True)
class Inputs:
    values: dict[str, str]

    @staticmethod
    def of(**given: str) -> "Inputs":
        defaults = {name: str(spec.get("default", "")) for name, spec in action()["inputs"].items()}
        unknown = set(given) - set(defaults)
        assert not unknown, f"action.yml has no input {unknown}"
        return Inputs({**defaults, **given})

    def evaluate(self, expression: str) -> str:
        """The few expressions the action uses: `inputs.NAME` and `inputs.NAME == 'VALUE'`."""
        match = re.fullmatch(r"inputs\.([\w-]+)(?:\s*==\s*'([^']*)')?", expression.strip())
        assert match, f"the test does not know how to evaluate {expression!r}"
        value = self.values[match.group(1)]
        return value if match.group(2) is None else str(value == match.group(2)).lower()

    def substitute(self, text: str) -> str:
        return EXPRESSION.sub(lambda m: self.evaluate(m.group(1)), text)

    def runs(self, step: dict[str, Any]) -> bool:
        condition = step.get("if")
        return condition is None or self.evaluate(EXPRESSION.sub(r"\1", str(condition))) == "true"


@pytest.fixture(scope="module")
def runner(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """A fresh venv on PATH, like the one setup-python gives, whose `python -m pip` can install
    notrig and its dependencies offline: this environment's packages are on its path (a .pth)
    and pip is told to use no index, install no dependencies, and build without isolation."""
    require_tool("git")
    root = tmp_path_factory.mktemp("runner")
    action_path = root / "action"
    listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=REPO,
                            capture_output=True, check=True).stdout.decode().split("\0")
    for name in filter(None, listed):
        if (REPO / name).is_file():
            (action_path / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / name, action_path / name)
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    purelib = subprocess.run([str(venv / "bin" / "python"), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    # Every site-packages this interpreter sees (its own, and any a .pth of its own adds).
    sites = [p for p in sys.path if p.endswith("site-packages") and Path(p).is_dir()]
    Path(purelib, "test-environment.pth").write_text("".join(f"{p}\n" for p in sites))
    return {
        **os.environ,
        "PATH": f"{venv / 'bin'}{os.pathsep}{os.environ['PATH']}",
        "GITHUB_ACTION_PATH": str(action_path),
        "PIP_NO_INDEX": "1",
        "PIP_NO_DEPS": "1",
        "PIP_NO_BUILD_ISOLATION": "0",  # pip reads this negated option inverted: 0 turns isolation off
        "CI": "",  # the runner's variable, not ours: the steps must not depend on it
    }


def run_steps(inputs: Inputs, env: dict[str, str], workspace: Path) -> list[tuple[str, subprocess.CompletedProcess[str]]]:
    """Every `run:` step whose `if:` holds, in order, until one fails (as the runner stops)."""
    done = []
    for step in action()["runs"]["steps"]:
        if "run" not in step or not inputs.runs(step):
            continue
        assert step.get("shell") == "bash", f"{step.get('name')}: a composite step must name its shell"
        step_env = {**env, **{k: inputs.substitute(str(v)) for k, v in step.get("env", {}).items()}}
        script = workspace / ".step.sh"
        script.write_text(inputs.substitute(step["run"]))
        proc = subprocess.run(["bash", "--noprofile", "--norc", "-eo", "pipefail", str(script)], cwd=workspace,
                              env=step_env, capture_output=True, text=True, timeout=300)
        done.append((step["name"], proc))
        if proc.returncode != 0:
            break
    return done


@pytest.fixture
def workspace(tmp_path: Path) -> Path:
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "smelly.c").write_text(SMELLY)
    (tmp_path / "src" / "clean.c").write_text("#include <math.h>\nfloat g(float x) { return cosf(x); }\n")
    return tmp_path


# --- the file itself -----------------------------------------------------------------------------


def test_action_is_composite_and_keeps_inputs_out_of_scripts() -> None:
    spec = action()
    assert spec["runs"]["using"] == "composite"
    assert {"paths", "args", "sarif", "sarif-file", "python-version"} <= set(spec["inputs"])
    for step in spec["runs"]["steps"]:
        # An input pasted into a script is shell code: `args: "$(curl ...)"` would run.
        assert not EXPRESSION.search(step.get("run", "")), f"{step.get('name')}: pass inputs through env"
    uses = [step["uses"] for step in spec["runs"]["steps"] if "uses" in step]
    assert uses == ["actions/setup-python@v5", "github/codeql-action/upload-sarif@v3"]


def test_sarif_upload_is_optional_and_uploads_what_was_written() -> None:
    steps = action()["runs"]["steps"]
    upload = next(s for s in steps if "upload-sarif" in s.get("uses", ""))
    writer = next(s for s in steps if "sarif" in s.get("run", ""))
    assert not Inputs.of().runs(upload) and not Inputs.of().runs(writer)
    assert Inputs.of(sarif="true").runs(upload) and Inputs.of(sarif="true").runs(writer)
    assert EXPRESSION.sub(r"\1", upload["with"]["sarif_file"]) == "inputs.sarif-file"
    assert "--exit-zero" in writer["run"]  # else the upload would be skipped when there are findings
    assert steps.index(writer) < steps.index(upload) < len(steps) - 1  # the check's status is the action's


# --- running it ----------------------------------------------------------------------------------


def test_install_step_installs_notrig_from_the_action_path(runner: dict[str, str], workspace: Path) -> None:
    install = next(s for s in action()["runs"]["steps"] if s.get("name") == "Install notrig")
    script = workspace / "install.sh"
    script.write_text(Inputs.of().substitute(install["run"]))
    proc = subprocess.run(["bash", "--noprofile", "--norc", "-eo", "pipefail", str(script)], cwd=workspace,
                          env=runner, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    notrig = shutil.which("notrig", path=runner["PATH"])
    assert notrig is not None and notrig.startswith(str(Path(runner["PATH"].split(os.pathsep)[0])))
    where = subprocess.run([notrig.replace("/notrig", "/python"), "-c", "import notrig; print(notrig.__file__)"],
                           capture_output=True, text=True, env=runner, check=True, cwd=workspace).stdout
    assert where.startswith(str(Path(runner["PATH"].split(os.pathsep)[0]).parent)), where  # not this checkout


def test_action_annotates_the_findings(runner: dict[str, str], workspace: Path) -> None:
    need_format("github")
    steps = run_steps(Inputs.of(paths="src", args="--select NT1"), runner, workspace)
    names = [name for name, _ in steps]
    assert names == ["Install notrig", "Check"], names
    check = steps[-1][1]
    assert check.returncode == 1, check.stderr  # findings fail the job
    warnings = [line for line in check.stdout.splitlines() if line.startswith("::warning")]
    assert len(warnings) == 1, check.stdout
    assert "file=src/smelly.c" in warnings[0] and "line=4" in warnings[0] and "NT101" in warnings[0]


def test_action_passes_args_and_paths_through(runner: dict[str, str], workspace: Path) -> None:
    need_format("github")
    steps = run_steps(Inputs.of(paths="src/clean.c", args="--exit-zero"), runner, workspace)
    name, check = steps[-1]
    assert name == "Check" and check.returncode == 0, check.stdout + check.stderr
    assert "::warning" not in check.stdout


def test_action_writes_sarif_when_asked(runner: dict[str, str], workspace: Path) -> None:
    need_format("github")
    need_format("sarif")
    steps = run_steps(Inputs.of(paths="src", sarif="true", **{"sarif-file": "report.sarif"}), runner, workspace)
    assert [name for name, _ in steps] == ["Install notrig", "Write the SARIF report", "Check"], steps
    assert steps[1][1].returncode == 0, steps[1][1].stderr
    report = json.loads((workspace / "report.sarif").read_text())
    results = [r for run in report["runs"] for r in run["results"]]
    assert [r["ruleId"] for r in results] == ["NT101"]


# --- the README's snippets -----------------------------------------------------------------------


def readme_yaml(heading: str) -> dict[str, Any]:
    text = (REPO / "README.md").read_text(encoding="utf-8")
    body = re.search(rf"^## {re.escape(heading)}\n(.*?)(?=^## |\Z)", text, flags=re.M | re.S)
    assert body, f"README has no '## {heading}'"
    block = re.search(r"^```yaml\n(.*?)^```$", body.group(1), flags=re.M | re.S)
    assert block, f"README's '{heading}' has no YAML block"
    return yaml.safe_load(block.group(1))


def test_readme_workflow_uses_the_action_with_its_inputs() -> None:
    workflow = readme_yaml("GitHub Action")
    steps = [step for job in workflow["jobs"].values() for step in job["steps"]]
    ours = [s for s in steps if str(s.get("uses", "")).startswith("notrig/notrig@")]
    assert len(ours) == 1, steps
    assert set(ours[0].get("with", {})) <= set(action()["inputs"])
    assert any(str(s.get("uses", "")).startswith("actions/checkout@") for s in steps)
    permissions = next(iter(workflow["jobs"].values())).get("permissions", workflow.get("permissions", {}))
    if ours[0].get("with", {}).get("sarif") in (True, "true"):
        assert permissions.get("security-events") == "write"


def test_readme_gitlab_job_writes_a_code_quality_report(runner: dict[str, str], workspace: Path) -> None:
    job = next(iter(readme_yaml("GitLab CI").values()))
    assert job["artifacts"]["reports"]["codequality"] == "gl-code-quality-report.json"
    assert job["artifacts"].get("when") == "always"  # the report matters most when the job fails
    checks = [line for line in job["script"] if line.startswith("notrig ")]
    assert checks and "--output-format gitlab" in checks[-1] and "gl-code-quality-report.json" in checks[-1]
    need_format("gitlab")
    install = next(s for s in action()["runs"]["steps"] if s.get("name") == "Install notrig")
    subprocess.run(["bash", "-c", install["run"]], env=runner, check=True, capture_output=True, timeout=300)
    proc = subprocess.run(["bash", "-eo", "pipefail", "-c", checks[-1]], cwd=workspace, env=runner,
                          capture_output=True, text=True, timeout=120)
    report = json.loads((workspace / "gl-code-quality-report.json").read_text())
    assert [item["check_name"] for item in report] == ["NT101"], proc.stderr
    assert report[0]["location"]["path"] == "src/smelly.c"
    assert report[0]["location"]["lines"]["begin"] == 4
