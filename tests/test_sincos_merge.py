"""Why NT403 is off by default: g++ -O2 already turns a sinf/cosf pair into one sincosf call.

Compiles a small program with g++ -O2 -S and reads the calls in the assembly (no timing)."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

from tools import require_tool

SOURCE = """
#include <math.h>
void pair_f(float x, float *s, float *c) { *s = sinf(x); *c = cosf(x); }
void pair_d(double x, double *s, double *c) { *s = sin(x); *c = cos(x); }
float sum_f(float x) { return sinf(x) + 2.0f * cosf(x); }
"""
CALL = re.compile(r"^\s*(?:call|jmp)\s+(\w+)(?:@PLT)?\s*$")
MATH = frozenset({"sin", "cos", "sinf", "cosf", "sincos", "sincosf"})


def calls_by_function(asm: str) -> dict[str, list[str]]:
    calls: dict[str, list[str]] = {}
    current = None
    for line in asm.splitlines():
        label = re.match(r"^(_Z\w+|[A-Za-z_]\w*):", line)
        if label:
            current = label.group(1)
        m = CALL.match(line)
        if m and current is not None and m.group(1) in MATH:
            calls.setdefault(current, []).append(m.group(1))
    return calls


def compile_to_assembly(tmp_path: Path, *flags: str) -> str:
    gxx = require_tool("g++")
    src = tmp_path / "pair.cpp"
    src.write_text(SOURCE)
    asm = tmp_path / "pair.s"
    subprocess.run([gxx, *flags, "-S", str(src), "-o", str(asm)], check=True, timeout=120)
    return asm.read_text()


def by_name(calls: dict[str, list[str]], name: str) -> list[str]:
    return next(v for k, v in calls.items() if name in k)


def test_gxx_O2_merges_the_pair_into_one_sincos(tmp_path: Path) -> None:
    calls = calls_by_function(compile_to_assembly(tmp_path, "-O2"))
    assert by_name(calls, "pair_f") == ["sincosf"]
    assert by_name(calls, "pair_d") == ["sincos"]
    assert by_name(calls, "sum_f") == ["sincosf"]


def test_without_optimization_the_pair_stays_two_calls(tmp_path: Path) -> None:
    # The check above can fail: at -O0 the same source calls sinf and cosf.
    calls = calls_by_function(compile_to_assembly(tmp_path, "-O0"))
    assert sorted(by_name(calls, "pair_f")) == ["cosf", "sinf"]
