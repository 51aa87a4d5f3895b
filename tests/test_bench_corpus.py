"""bench/corpus.py runs and prints finite figures (its --quick mode: glm's headers, one round),
and its ast-grep rules find what notrig's NT1 rules find on a small file of ours. No timing
threshold: the figures themselves come from the benchmark, not from a test."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

from tools import REPO, missing

BENCH = REPO / "bench" / "corpus.py"
CONFIG = REPO / "bench" / "astgrep" / "sgconfig.yml"


def astgrep() -> str:
    beside = Path(sys.executable).parent / "ast-grep"
    found = str(beside) if beside.is_file() else shutil.which("ast-grep")
    if found is None:
        missing("ast-grep is not installed (pip install -e '.[test]' installs ast-grep-cli)")
    return found


def test_quick_run_prints_finite_ratios(tmp_path: Path) -> None:
    astgrep()
    if not Path("/usr/include/glm/glm.hpp").is_file():
        missing("libglm-dev is not installed (scripts/install-deps installs it)")
    out = tmp_path / "figures.json"
    proc = subprocess.run([sys.executable, str(BENCH), "--quick", "--tree", str(tmp_path / "tree"), "--json", str(out)],
                          capture_output=True, text=True, timeout=600, check=False)
    assert proc.returncode == 0, proc.stderr
    figures = json.loads(out.read_text())
    assert figures["files"] > 100
    assert (tmp_path / "tree" / "libglm-dev" / "glm" / "glm.hpp").is_file()
    levels = {level["name"]: level for level in figures["levels"]}
    assert levels["every file"]["files"] == figures["files"]
    # Each level parses fewer files than the one before it and loses no finding on this real tree.
    order = ["every file", "names trig", "calls trig", "notrig"]
    assert all(levels[a]["files"] >= levels[b]["files"] for a, b in zip(order, order[1:]))
    assert 0 < levels["notrig"]["files"] < levels["names trig"]["files"]
    assert levels["notrig"]["findings"] > 0
    assert [levels[name]["missed"] for name in levels] == [0] * len(levels)
    assert [point["files"] for point in figures["scaling"]][:3] == [1, 10, 100]
    assert all(point["wall_s"] > 0 and point["peak_mib"] > 0 for point in figures["scaling"])
    modes = figures["modes"]
    assert set(modes) == {"read", "parse x2", "floor x2", "floor' x2", "notrig NT101", "notrig every rule",
                          "notrig cached", "ast-grep NT1"}
    for name, row in modes.items():
        assert row["problem"] == "", name
        for key in ("wall_s", "cpu_s", "peak_mib", "x_floor", "x_astgrep"):
            assert math.isfinite(row[key]) and row[key] > 0, (name, key, row[key])
    assert math.isfinite(figures["startup_s"]) and figures["startup_s"] > 0
    assert "x floor" in proc.stdout and "ast-grep NT1" in proc.stdout


# One line per NT1 form the ast-grep rules stand for, in the spellings they accept.
SAMPLE = """\
#include <cmath>
float a(float x) { return std::cos(std::acos(x)); }
float b(float x) { return sinf(acosf(x)); }
double c(double x) { return tan(atan(x)); }
float d(float y, float x) { return std::cos(std::atan2(y, x)); }
float e(float x) { return std::sin(2.0f * std::asin(x)); }
float f(float c) { return std::cos(std::acos(c) / 2.0f); }
float ok(float x) { return std::cos(x) + std::acos(x); }
float ok3(float c) { return std::cos(std::acos(c) / 3.0f); }
"""


def test_astgrep_rules_find_what_nt1_finds(tmp_path: Path) -> None:
    sg = astgrep()
    from tools import notrig_command

    (tmp_path / "sample.hpp").write_text(SAMPLE)
    sg_out = subprocess.run([sg, "scan", "-c", str(CONFIG), "--json=stream", str(tmp_path)],
                            capture_output=True, text=True, check=True).stdout
    sg_lines = sorted(json.loads(line)["range"]["start"]["line"] + 1 for line in sg_out.splitlines())
    nt_out = subprocess.run([*notrig_command(), "check", "--no-cache", "--exit-zero", "--select", "NT1",
                             "--output-format", "json-lines", str(tmp_path)], capture_output=True, text=True,
                            check=True).stdout
    nt_lines = sorted(json.loads(line)["location"]["row"] for line in nt_out.splitlines())
    assert sg_lines == nt_lines == [2, 3, 4, 5, 6, 7]
