"""NT402 and NT403 study: snapping to 8 directions without an angle, and whether g++ merges sin/cos.

NT402. One C++ program (g++ -O2, and again with -O2 -ffast-math) snaps N unit float vectors
(angles uniform on [-π, π), (cos, sin) rounded to float) to the nearest of 8 directions with
  original      atan2f, roundf(a / (π/4)) * (π/4), cosf, sinf (what the rule finds)
  thresholds    |x|, |y| against cos(π/8) = 0.92387953 (full float precision)
  thresholds6   the same with six-digit constants 0.923880
  grid+norm     g = round(v * 1.30656296) (1/(2 sin(π/8))), then g / |g|
  grid+scale    g = round(v * 1.30656296), times √½ when both components are non-zero
  fix           what NT402's C fix writes: v / hypotf(v.x, v.y) (one hypotf call) into a
                float[2], then the reference library's trigfree_snap8 (rules/reference/trigfree.h)
  fix-sqrt      the same normalized by sqrtf(x*x + y*y) instead (not what notrig writes: it
                over/underflows outside about [1e-19, 1.8e19], where atan2 does not)
  ratio         |y| against tan(π/8) |x| and |x| against tan(π/8) |y| (0.41421356): needs no
                unit input (not in the reference library; measured to say whether it should be)
and counts, per form, the vectors whose direction differs from the original and from the exact
nearest direction (the angle in double precision, atan2 of the float vector, rounded to the
nearest multiple of π/4). Then the same vectors scaled by a length uniform in [1/4, 4] and not
normalized: the fraction of wrong snaps of each trig-free form. Speed: each form's loop over the
vectors is timed in interleaved rounds (ABBA order, the fastest sample of each side per round);
the figure is the median over rounds of original time / form time.

GLSL: the same snap as a GLSL function and as `notrig check --fix --unsafe-fixes` rewrites it
(snap8(normalize(v)), the reference's definition pasted), each in a compute shader on Mesa's
llvmpipe (moderngl, EGL, one llvmpipe thread) whose invocations apply it 512 times to vectors
of any length; interleaved rounds as above, median of original time / fixed time.

NT403. g++ -O2 -S of a function computing sinf(x) and cosf(x) (and sin/cos in double): the
calls in the assembly. HLSL, CUDA and Metal speeds cannot be measured here (no such GPU or
compiler): none is claimed.

    .venv/bin/python bench/snap.py [--quick] [--json rules/studies/snap.json] [--rounds N]

`--quick` uses 10^5 vectors and 3 rounds: a smoke run, no figure to quote.
"""

from __future__ import annotations

import argparse
import json
import platform
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

CXX = "g++"
REFERENCE = Path(__file__).resolve().parent.parent / "rules" / "reference"
CONFIGS = {"g++ -O2": ["-O2"], "g++ -O2 -ffast-math": ["-O2", "-ffast-math"]}
FORMS = ("original", "thresholds", "thresholds6", "grid+norm", "grid+scale", "fix", "fix-sqrt", "ratio")

PROGRAM = r"""
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "trigfree.h"

struct V { float x, y; };

// The direction index 0..7 (k * pi/4) of a snapped unit vector.
static int index_of(V s) {
    double a = std::atan2((double)s.y, (double)s.x);
    int k = (int)std::lround(a / (M_PI / 4));
    return (k + 8) % 8;
}

__attribute__((noinline)) void original(const V *in, V *out, int n) {
    for (int i = 0; i < n; ++i) {
        float a = atan2f(in[i].y, in[i].x);
        float q = roundf(a / 0.78539816f) * 0.78539816f;
        out[i] = V{cosf(q), sinf(q)};
    }
}

template <int SIX>
__attribute__((noinline)) void thresholds(const V *in, V *out, int n) {
    const float c8 = SIX ? 0.923880f : 0.92387953f;
    for (int i = 0; i < n; ++i) {
        float x = in[i].x, y = in[i].y, ax = std::fabs(x), ay = std::fabs(y);
        V r;
        if (ax >= c8) r = V{std::copysign(1.0f, x), 0.0f};
        else if (ay >= c8) r = V{0.0f, std::copysign(1.0f, y)};
        else r = V{std::copysign(0.70710678f, x), std::copysign(0.70710678f, y)};
        out[i] = r;
    }
}

__attribute__((noinline)) void grid_norm(const V *in, V *out, int n) {
    for (int i = 0; i < n; ++i) {
        float gx = std::round(in[i].x * 1.30656296f), gy = std::round(in[i].y * 1.30656296f);
        float inv = 1.0f / std::sqrt(gx * gx + gy * gy);
        out[i] = V{gx * inv, gy * inv};
    }
}

__attribute__((noinline)) void grid_scale(const V *in, V *out, int n) {
    for (int i = 0; i < n; ++i) {
        float gx = std::round(in[i].x * 1.30656296f), gy = std::round(in[i].y * 1.30656296f);
        float k = (gx != 0.0f && gy != 0.0f) ? 0.70710678f : 1.0f;
        out[i] = V{gx * k, gy * k};
    }
}

__attribute__((noinline)) void fix(const V *in, V *out, int n) {
    for (int i = 0; i < n; ++i) {
        float x = in[i].x, y = in[i].y;
        float snapped_length = hypotf(x, y);
        float snapped[2] = {x / snapped_length, y / snapped_length};
        trigfree_snap8(snapped);
        out[i] = V{snapped[0], snapped[1]};
    }
}

__attribute__((noinline)) void fix_sqrt(const V *in, V *out, int n) {
    for (int i = 0; i < n; ++i) {
        float x = in[i].x, y = in[i].y;
        float length = sqrtf(x * x + y * y);
        float snapped[2] = {x / length, y / length};
        trigfree_snap8(snapped);
        out[i] = V{snapped[0], snapped[1]};
    }
}

__attribute__((noinline)) void ratio(const V *in, V *out, int n) {
    const float t8 = 0.41421356f;  // tan(pi/8)
    for (int i = 0; i < n; ++i) {
        float x = in[i].x, y = in[i].y, ax = std::fabs(x), ay = std::fabs(y);
        V r;
        if (ay <= t8 * ax) r = V{std::copysign(1.0f, x), 0.0f};
        else if (ax <= t8 * ay) r = V{0.0f, std::copysign(1.0f, y)};
        else r = V{std::copysign(0.70710678f, x), std::copysign(0.70710678f, y)};
        out[i] = r;
    }
}

typedef void (*Form)(const V *, V *, int);
static const Form forms[] = {original, thresholds<0>, thresholds<1>, grid_norm, grid_scale, fix, fix_sqrt, ratio};
static const int NFORMS = 8;

static double seconds(Form f, const V *in, V *out, int n) {
    auto t0 = std::chrono::steady_clock::now();
    f(in, out, n);
    auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double>(t1 - t0).count();
}

int main(int argc, char **argv) {
    int n = std::atoi(argv[1]);
    int rounds = std::atoi(argv[2]);
    std::mt19937_64 rng(20261213);
    std::uniform_real_distribution<double> angle(-M_PI, M_PI), length(0.25, 4.0);
    std::vector<V> unit(n), scaled(n), out(n), ref_out(n);
    std::vector<int> exact(n);
    for (int i = 0; i < n; ++i) {
        double t = angle(rng);
        unit[i] = V{(float)std::cos(t), (float)std::sin(t)};
        double l = length(rng);
        scaled[i] = V{(float)(unit[i].x * l), (float)(unit[i].y * l)};
        exact[i] = (int)((std::lround(std::atan2((double)unit[i].y, (double)unit[i].x) / (M_PI / 4)) + 8) % 8);
    }
    original(unit.data(), ref_out.data(), n);
    std::vector<int> orig(n);
    for (int i = 0; i < n; ++i) orig[i] = index_of(ref_out[i]);
    for (int f = 0; f < NFORMS; ++f) {
        forms[f](unit.data(), out.data(), n);
        long vs_orig = 0, vs_exact = 0, not_unit = 0;
        for (int i = 0; i < n; ++i) {
            int k = index_of(out[i]);
            vs_orig += k != orig[i];
            vs_exact += k != exact[i];
            not_unit += std::fabs(std::hypot(out[i].x, out[i].y) - 1.0) > 1e-6;
        }
        forms[f](scaled.data(), out.data(), n);
        long wrong_direction = 0, wrong_length = 0;
        for (int i = 0; i < n; ++i) {
            bool direction = index_of(out[i]) != exact[i];
            wrong_direction += direction;
            wrong_length += !direction && std::fabs(std::hypot(out[i].x, out[i].y) - 1.0) > 1e-6;
        }
        std::printf("agree %d %ld %ld %ld %ld %ld\n", f, vs_orig, vs_exact, not_unit, wrong_direction, wrong_length);
    }
    // Speed: ABBA rounds of the original against each form, fastest of 2 samples per side.
    for (int r = 0; r < rounds; ++r) {
        for (int f = 1; f < NFORMS; ++f) {
            double a = 1e9, b = 1e9;
            for (int s = 0; s < 2; ++s) {
                if ((r + s) % 2 == 0) { a = std::min(a, seconds(forms[0], unit.data(), out.data(), n)); b = std::min(b, seconds(forms[f], unit.data(), out.data(), n)); }
                else { b = std::min(b, seconds(forms[f], unit.data(), out.data(), n)); a = std::min(a, seconds(forms[0], unit.data(), out.data(), n)); }
            }
            std::printf("speed %d %d %.9g %.9g\n", r, f, a, b);
        }
    }
    return 0;
}
"""

MERGE_SOURCE = r"""
#include <math.h>
void pair_f(float x, float *s, float *c) { *s = sinf(x); *c = cosf(x); }
void pair_d(double x, double *s, double *c) { *s = sin(x); *c = cos(x); }
"""

GLSL_NAIVE = """const float NT_PI = 3.14159265;
vec2 nt_snap(vec2 v)
{
    float a = atan(v.y, v.x);
    float q = round(a / (NT_PI / 4.0)) * (NT_PI / 4.0);
    return vec2(cos(q), sin(q));
}
"""
GLSL_VECTORS = 1 << 16
GLSL_LOCAL = 64


def glsl_shader(functions: str) -> str:
    return f"""#version 430
layout(local_size_x = {GLSL_LOCAL}) in;
layout(std430, binding = 0) readonly buffer Inputs {{ vec4 data[]; }};
layout(std430, binding = 1) writeonly buffer Sums {{ float sums[]; }};
{functions}
void main() {{
    uint gid = gl_GlobalInvocationID.x;
    vec4 d = data[gid & {GLSL_VECTORS // 2 - 1}u];
    vec2 acc = vec2(0.0);
    for (uint j = 0u; j < 256u; ++j) {{
        acc += nt_snap(d.xy) + nt_snap(d.zw);
        d = d.yzwx * 0.99999994;
    }}
    sums[gid] = acc.x + acc.y;
}}
"""


def fixed_glsl(workdir: Path) -> str:
    """GLSL_NAIVE as notrig fixes it (the real console script beside this interpreter)."""
    path = workdir / "snap.glsl"
    path.write_text(GLSL_NAIVE)
    notrig = Path(sys.executable).parent / "notrig"
    subprocess.run([str(notrig), "check", "--select", "NT402", "--no-cache", "--fix", "--unsafe-fixes", "--exit-zero",
                    "-q", str(path)], check=True, capture_output=True)
    fixed = path.read_text()
    if "atan" in fixed or "snap8(" not in fixed:
        raise RuntimeError(f"notrig did not rewrite the GLSL snap:\n{fixed}")
    return fixed


def glsl_speed(workdir: Path, rounds: int, groups: int) -> list[float] | None:
    """Original/fixed time ratios per round on llvmpipe, or None without moderngl/EGL."""
    import os
    import time

    os.environ.setdefault("LP_NUM_THREADS", "1")
    try:
        import moderngl
        import numpy as np

        ctx = moderngl.create_standalone_context(backend="egl", require=430)
    except Exception as error:  # no moderngl, no EGL: say so, measure nothing
        print(f"GLSL on llvmpipe not measured: {error}", file=sys.stderr)
        return None
    rng = np.random.default_rng(20261213)
    data = ctx.buffer(rng.uniform(-1.0, 1.0, 2 * GLSL_VECTORS).astype(np.float32).tobytes())
    sums = ctx.buffer(reserve=groups * GLSL_LOCAL * 4)
    data.bind_to_storage_buffer(0)
    sums.bind_to_storage_buffer(1)
    programs = [ctx.compute_shader(glsl_shader(GLSL_NAIVE)), ctx.compute_shader(glsl_shader(fixed_glsl(workdir)))]

    def timed(program) -> float:
        ctx.finish()
        t0 = time.perf_counter()
        program.run(groups)
        ctx.finish()
        return time.perf_counter() - t0

    for program in programs:
        timed(program)  # JIT and warm
    ratios = []
    for r in range(rounds):
        best = [float("inf"), float("inf")]
        for s in range(2):
            order = (0, 1) if (r + s) % 2 == 0 else (1, 0)
            for side in order:
                best[side] = min(best[side], timed(programs[side]))
        ratios.append(best[0] / best[1])
    return ratios


_CALL = re.compile(r"\b(?:call|jmp)\s+(sincosf|sincos|sinf|cosf|sin|cos)(?:@PLT)?\b")


def compiler_version() -> str:
    return subprocess.run([CXX, "--version"], capture_output=True, text=True, check=True).stdout.splitlines()[0]


def merge_calls(workdir: Path) -> dict[str, list[str]]:
    """The math calls g++ -O2 emits for each function of MERGE_SOURCE."""
    src = workdir / "pair.cpp"
    src.write_text(MERGE_SOURCE)
    asm = workdir / "pair.s"
    subprocess.run([CXX, "-O2", "-S", str(src), "-o", str(asm)], check=True)
    calls: dict[str, list[str]] = {}
    current = ""
    for line in asm.read_text().splitlines():
        label = re.match(r"^(_Z\w+|\w+):", line)
        if label:
            current = "pair_f" if "pair_f" in label.group(1) else "pair_d" if "pair_d" in label.group(1) else ""
        m = _CALL.search(line)
        if m and current:
            calls.setdefault(current, []).append(m.group(1))
    return calls


def run_config(flags: list[str], n: int, rounds: int, workdir: Path) -> tuple[dict[str, dict], dict[str, list[float]]]:
    src = workdir / "snap_bench.cpp"
    src.write_text(PROGRAM)
    exe = workdir / ("snap_" + "_".join(f.strip("-") for f in flags))
    subprocess.run([CXX, "-std=c++17", f"-I{REFERENCE}", *flags, str(src), "-o", str(exe)], check=True)
    out = subprocess.run([str(exe), str(n), str(rounds)], capture_output=True, text=True, check=True).stdout
    agreement: dict[str, dict] = {}
    ratios: dict[str, list[float]] = {f: [] for f in FORMS[1:]}
    for line in out.splitlines():
        parts = line.split()
        if parts[0] == "agree":
            f, vs_orig, vs_exact, not_unit, direction, length = (int(p) for p in parts[1:])
            agreement[FORMS[f]] = {"differs_from_original": vs_orig, "differs_from_exact": vs_exact,
                                   "not_unit": not_unit, "wrong_direction_without_normalize": direction,
                                   "right_direction_wrong_length_without_normalize": length}
        elif parts[0] == "speed":
            _, f, a, b = int(parts[1]), int(parts[2]), float(parts[3]), float(parts[4])
            ratios[FORMS[f]].append(a / b)
    return agreement, ratios


def median(values: list[float]) -> float:
    s = sorted(values)
    k = len(s) // 2
    return s[k] if len(s) % 2 else (s[k - 1] + s[k]) / 2


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--json", type=Path)
    parser.add_argument("--rounds", type=int, default=15)
    args = parser.parse_args(argv)
    if shutil.which(CXX) is None:
        print(f"{CXX} not found", file=sys.stderr)
        return 2
    n = 100_000 if args.quick else 10_000_000
    rounds = 3 if args.quick else args.rounds
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        results = {name: run_config(flags, n, rounds, workdir) for name, flags in CONFIGS.items()}
        calls = merge_calls(workdir)
        glsl = glsl_speed(workdir, rounds, 16 if args.quick else 256)
    agreement = results["g++ -O2"][0]
    speed = {config: {form: median(r) for form, r in ratios.items()} for config, (_, ratios) in results.items()}
    print(f"NT402: {n} unit float vectors, {compiler_version()}, {platform.machine()}")
    print(f"{'form':<12} {'!= original':>12} {'!= exact':>10} {'|v| in [1/4,4]: wrong dir':>26} {'not unit':>9}  " +
          "  ".join(f"{c:>20}" for c in CONFIGS))
    for form in FORMS:
        a = agreement[form]
        speeds = "  ".join(f"{speed[c][form]:>19.2f}x" if form in speed[c] else f"{'1 (baseline)':>20}" for c in CONFIGS)
        print(f"{form:<12} {a['differs_from_original']:>12} {a['differs_from_exact']:>10} "
              f"{100 * a['wrong_direction_without_normalize'] / n:>25.1f}% "
              f"{100 * a['right_direction_wrong_length_without_normalize'] / n:>8.1f}%  {speeds}")
    if glsl is not None:
        speed["llvmpipe"] = {"snap8(normalize(v))": median(glsl)}
        print(f"GLSL, llvmpipe: original / snap8(normalize(v)) {median(glsl):.2f}x "
              f"(rounds {min(glsl):.2f}-{max(glsl):.2f}x)")
    print(f"NT403: g++ -O2 -S calls: {calls}")
    if args.json:
        write_json(args.json, n, rounds, agreement, speed, calls)
    return 0


def write_json(path: Path, n: int, rounds: int, agreement: dict, speed: dict, calls: dict) -> None:
    command = "bench/snap.py --json rules/studies/snap.json"
    o2, fast = speed["g++ -O2"], speed["g++ -O2 -ffast-math"]
    wrong = {f: 100 * agreement[f]["wrong_direction_without_normalize"] / n for f in FORMS[1:]}
    length = {f: 100 * agreement[f]["right_direction_wrong_length_without_normalize"] / n for f in FORMS[1:]}
    lines_402 = [
        f"{n:.0e} unit float vectors snapped to 8 directions; {compiler_version()}.",
        "Directions different from the atan2/round/cos/sin original: " + ", ".join(
            f"{f} {agreement[f]['differs_from_original']}" for f in FORMS[1:]) + ".",
        "Different from the exact nearest direction (angle in double): " + ", ".join(
            f"{f} {agreement[f]['differs_from_exact']}" for f in FORMS) + ".",
        "For |v| uniform in [1/4, 4], not normalized: wrong direction " + ", ".join(
            f"{f} {wrong[f]:.1f}%" for f in FORMS[1:]) + "; right direction but not unit length " + ", ".join(
            f"{f} {length[f]:.1f}%" for f in FORMS[1:]) + " (the original is exact: atan2 ignores the length).",
        "Speed original/form, g++ -O2: " + ", ".join(f"{f} {o2[f]:.2f}x" for f in FORMS[1:])
        + "; -O2 -ffast-math: " + ", ".join(f"{f} {fast[f]:.2f}x" for f in FORMS[1:])
        + f" (median of {rounds} interleaved rounds).",
    ]
    if "llvmpipe" in speed:
        lines_402.append(f"GLSL on llvmpipe, original / snap8(normalize(v)) as notrig writes it: "
                         f"{speed['llvmpipe']['snap8(normalize(v))']:.2f}x (median of {rounds} interleaved rounds).")
    merged = calls.get("pair_f") == ["sincosf"] and calls.get("pair_d") == ["sincos"]
    lines_403 = [
        f"g++ -O2 -S ({compiler_version()}): sinf(x) and cosf(x) compile to {calls.get('pair_f')}, "
        f"sin(x) and cos(x) to {calls.get('pair_d')}: "
        + ("the pair is already one sincos call." if merged else "NOT merged."),
        "HLSL, CUDA and Metal speeds are not measurable here (no such GPU or compiler): no gain is claimed.",
    ]
    study = [
        {"rule": "NT402", "title": "Snapping to 8 directions without an angle", "command": command,
         "lines": lines_402, "data": {"vectors": n, "rounds": rounds, "agreement": agreement, "speed": speed}},
        {"rule": "NT403", "title": "g++ already merges sin/cos pairs", "command": command,
         "lines": lines_403, "data": {"calls": calls, "merged": merged}},
    ]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(study, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    sys.exit(main())
