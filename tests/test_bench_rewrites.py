"""bench/rewrites.py covers every rewrite the rules ship, and its smallest run produces ratios.

A smoke test, not a measurement: `--quick` times one rewrite per rule (g++ -O2 and llvmpipe,
float, a few rounds) and the test only checks that each ratio is a positive finite number and
that the rewrite is the one notrig wrote. No timing threshold: the machine may be busy.
"""

from __future__ import annotations

import importlib.util
import json
import math
import re
import subprocess
import sys

import pytest

from notrig.rules import RULES
from tools import REPO, missing, require_tool

BENCH = REPO / "bench" / "rewrites.py"
TRIG = re.compile(r"\b(?:std::)?(?:sin|cos|tan|asin|acos|atan|atan2)f?\s*\(")


def load_bench():
    spec = importlib.util.spec_from_file_location("bench_rewrites", BENCH)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while the class is built
    spec.loader.exec_module(module)
    return module


def shipped_rewrites() -> set[tuple[str, str]]:
    return {(rule.code, rw.pattern) for rule in RULES
            for rw in tuple(getattr(rule, "rewrites", ())) + tuple(getattr(rule, "vectors", ()))}


def test_plan_covers_every_rewrite_of_every_rule():
    bench = load_bench()
    planned = [(c.rule, c.pattern) for c in bench.plan()]
    assert len(planned) == len(set(planned)), "a rewrite is planned twice"
    assert set(planned) == shipped_rewrites()


def test_quick_plan_takes_one_rewrite_per_rule():
    bench = load_bench()
    with_rewrites = {code for code, _ in shipped_rewrites()}
    assert sorted(c.rule for c in bench.quick_plan()) == sorted(with_rewrites)


def gl_available() -> bool:
    probe = ("import moderngl; moderngl.create_standalone_context(backend='egl', require=430)")
    return subprocess.run([sys.executable, "-c", probe], capture_output=True, timeout=60).returncode == 0


def test_quick_run_gives_a_ratio_for_each_rewrite_in_cpp_and_glsl(tmp_path):
    require_tool("g++")
    if not gl_available():
        missing("no OpenGL 4.3 context through EGL (Mesa llvmpipe: scripts/install-deps installs it)")
    out = tmp_path / "rewrites.json"
    run = subprocess.run([sys.executable, str(BENCH), "--quick", "--json", str(out)],
                         capture_output=True, text=True, timeout=120, cwd=REPO)
    assert run.returncode == 0, run.stderr[-3000:]
    data = json.loads(out.read_text())
    assert {"command", "cpu", "compiler", "mesa"} <= set(data["generated"])
    bench = load_bench()
    results = {(r["rule"], r["pattern"], r["config"], r["precision"]): r for r in data["results"]}
    expected = {(c.rule, c.pattern, config, "float") for c in bench.quick_plan() for config in ("g++ -O2", "llvmpipe")}
    assert set(results) == expected
    for key, r in results.items():
        for field in ("ratio", "ratio_min", "ratio_max"):
            assert math.isfinite(r[field]) and r[field] > 0, (key, field, r[field])
        assert r["ratio_min"] <= r["ratio"] <= r["ratio_max"], key
        assert r["rounds"] >= 1
        assert TRIG.search(r["naive"]) and not TRIG.search(r["rewrite"]), (key, r["naive"], r["rewrite"])
    # the table names every measurement
    for rule, pattern, config, _ in expected:
        assert any(rule in line and pattern in line and config in line for line in run.stdout.splitlines())


@pytest.mark.parametrize("language", ["cpp", "glsl"])
def test_naive_sources_spell_each_pattern_in_the_language(language):
    bench = load_bench()
    source = bench.naive_source(bench.plan(), language, "float")
    assert "$" not in source
    if language == "glsl":
        assert "atan2" not in source and "std::" not in source
    else:
        assert "0.5f" in source and "glm::vec2" in source
