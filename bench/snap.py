"""NT402 and NT403 study: snapping to 8 directions without an angle, and whether g++ merges sin/cos.

NT402. One C++ program (g++ -O2, and again with -O2 -ffast-math) snaps N unit float vectors
(angles uniform on [-π, π), (cos, sin) rounded to float) to the nearest of 8 directions with
  original      atan2f, roundf(a / (π/4)) * (π/4), cosf, sinf (what the rule finds)
  thresholds    |x|, |y| against cos(π/8) = 0.92387953 (full float precision)
  thresholds6   the same with six-digit constants 0.923880
  grid+norm     g = round(v * 1.30656296) (1/(2 sin(π/8))), then g / |g|
  grid+scale    g = round(v * 1.30656296), times √½ when both components are non-zero
  fix           what NT402's C fix writes: v copied into a float[2], not normalized, then the
                reference library's trigfree_snap8 (rules/reference/trigfree.h: the ratio form)
  hypot+grid    NT402's former fix: v / hypotf(v.x, v.y) (one hypotf call), then the grid+scale
                snap the reference had then (it needed a unit vector)
  ratio         |y| against tan(π/8) |x| and |x| against tan(π/8) |y| (0.41421356), written
                inline here: needs no unit input
and counts, per form, the vectors whose direction differs from the original and from the exact
nearest direction (the angle in double precision, atan2 of the float vector, rounded to the
nearest multiple of π/4). Then the same vectors scaled by a length uniform in [1/4, 4] and not
normalized: the fraction of wrong snaps of each trig-free form. Speed: each form's loop over the
vectors is timed in interleaved rounds (ABBA order, the fastest sample of each side per round);
the figure is the median over rounds of original time / form time.

Lengths (g++ -O2 only): 10^7 vectors of lengths 10^U(-30, 30) and uniform angles, rounded to
float and kept in double, then 10^6 within 1e-6 rad (float) / 1e-14 rad (double) of a sector
boundary: how many trigfree_snap8 / trigfree_snap8_d and the atan2 originals (float and double)
put in another direction than the exact nearest one (decided exactly in a wider type), and how
many the reference puts elsewhere than the original of its precision.

GLSL: the same snap as a GLSL function and as `notrig check --fix --unsafe-fixes` rewrites it
(snap8(v), the reference's definition pasted), each in a compute shader on Mesa's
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
FORMS = ("original", "thresholds", "thresholds6", "grid+norm", "grid+scale", "fix", "hypot+grid", "ratio")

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
        float snapped[2] = {in[i].x, in[i].y};
        trigfree_snap8(snapped);
        out[i] = V{snapped[0], snapped[1]};
    }
}

// NT402's former fix: one hypotf, the division, then the grid snap the reference had then.
__attribute__((noinline)) void hypot_grid(const V *in, V *out, int n) {
    for (int i = 0; i < n; ++i) {
        float x = in[i].x, y = in[i].y;
        float snapped_length = hypotf(x, y);
        float gx = std::round(x / snapped_length * 1.30656296f), gy = std::round(y / snapped_length * 1.30656296f);
        float k = (gx != 0.0f && gy != 0.0f) ? 0.70710678f : 1.0f;
        out[i] = V{gx * k, gy * k};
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
static const Form forms[] = {original, thresholds<0>, thresholds<1>, grid_norm, grid_scale, fix, hypot_grid, ratio};
static const int NFORMS = 8;

// The exact nearest of the 8 directions (index k: k pi/4) of (x, y), computed in W, a wider type
// in which it is exact: |y| < tan(pi/8) |x| iff (|x| + |y|)^2 < 2 x^2. Near a boundary |x| and |y|
// are within a factor 4, so the sum has at most 2 bits more than the input type and its square
// fits W (double for float inputs: 2 * 26 <= 53; __float128 for double: 2 * 55 <= 113); far
// from one, W's rounding cannot change the answer. No vector lies exactly on a boundary.
template <class W>
static int exact_index(W x, W y) {
    W ax = x < 0 ? -x : x, ay = y < 0 ? -y : y, s = ax + ay;
    if (ax == 0 && ay == 0) return 0;
    if (s * s < 2 * ax * ax) return x >= 0 ? 0 : 4;
    if (s * s < 2 * ay * ay) return y >= 0 ? 2 : 6;
    return x > 0 ? (y > 0 ? 1 : 7) : (y > 0 ? 3 : 5);
}

static int index_of2(double x, double y) {
    int k = (int)std::lround(std::atan2(y, x) / (M_PI / 4));
    return (k + 8) % 8;
}

// Lengths 10^U(-30, 30), angles uniform (bins of 10 decades), then angles within 1e-6 (float) /
// 1e-14 (double) rad of a boundary (2k + 1) pi/8: how often each snap differs from the exact
// nearest direction. Forms: 0 atan2f original, 1 trigfree_snap8, 2 atan2 original (double),
// 3 trigfree_snap8_d, 4 trigfree_snap8 != original, 5 trigfree_snap8_d != double original.
static void length_study(long n) {
    std::mt19937_64 rng(20261214);
    std::uniform_real_distribution<double> angle(-M_PI, M_PI), decades(-30.0, 30.0), unit(-1.0, 1.0);
    std::uniform_int_distribution<int> boundary(0, 7);
    for (int near = 0; near < 2; ++near) {
        long wrong[6][6] = {{0}}, count[6] = {0};
        long m = near ? n / 10 : n;
        for (long i = 0; i < m; ++i) {
            double t = near ? (2 * boundary(rng) + 1) * M_PI / 8 - M_PI : angle(rng);
            double e = decades(rng);
            double tf = near ? t + unit(rng) * 1e-6 : t, td = near ? t + unit(rng) * 1e-14 : t;
            double l = std::pow(10.0, e);
            int bin = near ? 0 : std::min(5, (int)((e + 30.0) / 10.0));
            float fx = (float)(std::cos(tf) * l), fy = (float)(std::sin(tf) * l);
            double dx = std::cos(td) * l, dy = std::sin(td) * l;
            int ef = exact_index<double>(fx, fy), ed = exact_index<__float128>(dx, dy);
            float a = atan2f(fy, fx), q = roundf(a / 0.78539816f) * 0.78539816f;
            int of = index_of2(cosf(q), sinf(q));
            float sf[2] = {fx, fy};
            trigfree_snap8(sf);
            int rf = index_of2(sf[0], sf[1]);
            double ad = std::atan2(dy, dx), qd = std::round(ad / (M_PI / 4)) * (M_PI / 4);
            int od = index_of2(std::cos(qd), std::sin(qd));
            double sd[2] = {dx, dy};
            trigfree_snap8_d(sd);
            int rd = index_of2(sd[0], sd[1]);
            ++count[bin];
            wrong[bin][0] += of != ef; wrong[bin][1] += rf != ef; wrong[bin][2] += od != ed;
            wrong[bin][3] += rd != ed; wrong[bin][4] += rf != of; wrong[bin][5] += rd != od;
        }
        for (int b = 0; b < (near ? 1 : 6); ++b)
            std::printf("%s %d %ld %ld %ld %ld %ld %ld %ld\n", near ? "near" : "lengths", b, count[b], wrong[b][0],
                        wrong[b][1], wrong[b][2], wrong[b][3], wrong[b][4], wrong[b][5]);
    }
}

static double seconds(Form f, const V *in, V *out, int n) {
    auto t0 = std::chrono::steady_clock::now();
    f(in, out, n);
    auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double>(t1 - t0).count();
}

int main(int argc, char **argv) {
    int n = std::atoi(argv[1]);
    int rounds = std::atoi(argv[2]);
    if (argc > 3) length_study(n);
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
    code = re.sub(r"//.*", "", fixed)  # the pasted definition's comments may name atan
    if "atan" in code or "snap8(" not in code:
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


LENGTH_FORMS = ("original f32", "snap8 f32", "original f64", "snap8 f64", "snap8 f32 != original", "snap8 f64 != original")
LENGTH_BINS = ("1e-30..1e-20", "1e-20..1e-10", "1e-10..1", "1..1e10", "1e10..1e20", "1e20..1e30")


def run_config(flags: list[str], n: int, rounds: int, workdir: Path,
               lengths: dict | None = None) -> tuple[dict[str, dict], dict[str, list[float]]]:
    src = workdir / "snap_bench.cpp"
    src.write_text(PROGRAM)
    exe = workdir / ("snap_" + "_".join(f.strip("-") for f in flags))
    subprocess.run([CXX, "-std=c++17", f"-I{REFERENCE}", *flags, str(src), "-o", str(exe)], check=True)
    extra = ["lengths"] if lengths is not None else []
    out = subprocess.run([str(exe), str(n), str(rounds), *extra], capture_output=True, text=True, check=True).stdout
    agreement: dict[str, dict] = {}
    ratios: dict[str, list[float]] = {f: [] for f in FORMS[1:]}
    for line in out.splitlines():
        parts = line.split()
        if parts[0] == "agree":
            f, vs_orig, vs_exact, not_unit, direction, length = (int(p) for p in parts[1:])
            agreement[FORMS[f]] = {"differs_from_original": vs_orig, "differs_from_exact": vs_exact,
                                   "not_unit": not_unit, "wrong_direction_without_normalize": direction,
                                   "right_direction_wrong_length_without_normalize": length}
        elif parts[0] in ("lengths", "near") and lengths is not None:
            label = LENGTH_BINS[int(parts[1])] if parts[0] == "lengths" else "near a boundary"
            lengths[label] = {"vectors": int(parts[2]), **dict(zip(LENGTH_FORMS, (int(p) for p in parts[3:])))}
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
        lengths: dict[str, dict] = {}
        results = {name: run_config(flags, n, rounds, workdir, lengths if name == "g++ -O2" else None)
                   for name, flags in CONFIGS.items()}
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
    print("Against the exact nearest direction (wrong counts):")
    print(f"{'lengths':<16} {'vectors':>9} " + " ".join(f"{f:>22}" for f in LENGTH_FORMS))
    for label, row in lengths.items():
        print(f"{label:<16} {row['vectors']:>9} " + " ".join(f"{row[f]:>22}" for f in LENGTH_FORMS))
    if glsl is not None:
        speed["llvmpipe"] = {"snap8(v)": median(glsl)}
        print(f"GLSL, llvmpipe: original / snap8(v) {median(glsl):.2f}x "
              f"(rounds {min(glsl):.2f}-{max(glsl):.2f}x)")
    print(f"NT403: g++ -O2 -S calls: {calls}")
    if args.json:
        write_json(args.json, n, rounds, agreement, speed, calls, lengths)
    return 0


def write_json(path: Path, n: int, rounds: int, agreement: dict, speed: dict, calls: dict, lengths: dict) -> None:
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
    spread = {k: v for k, v in lengths.items() if k != "near a boundary"}
    total = {f: sum(row[f] for row in spread.values()) for f in LENGTH_FORMS}
    lines_402.append(
        f"{sum(row['vectors'] for row in spread.values()):.0e} vectors of lengths 1e-30..1e30 (10^U(-30, 30)), against the "
        "exact nearest direction: " + ", ".join(f"{f} {total[f]}" for f in LENGTH_FORMS[:4])
        + f"; the reference differs from the atan2 original in {total[LENGTH_FORMS[4]]} (f32) and "
        f"{total[LENGTH_FORMS[5]]} (f64); per 10 decades, snap8 f32/f64 wrong: "
        + ", ".join(f"{k} {v['snap8 f32']}/{v['snap8 f64']}" for k, v in spread.items()) + ".")
    if "near a boundary" in lengths:
        near = lengths["near a boundary"]
        lines_402.append(
            f"{near['vectors']:.0e} vectors within 1e-6 rad (f32) / 1e-14 rad (f64) of a sector boundary, any length: "
            "wrong " + ", ".join(f"{f} {near[f]}" for f in LENGTH_FORMS[:4])
            + f"; reference != original {near[LENGTH_FORMS[4]]} (f32), {near[LENGTH_FORMS[5]]} (f64).")
    if "llvmpipe" in speed:
        lines_402.append(f"GLSL on llvmpipe, original / snap8(v) as notrig writes it: "
                         f"{speed['llvmpipe']['snap8(v)']:.2f}x (median of {rounds} interleaved rounds).")
    merged = calls.get("pair_f") == ["sincosf"] and calls.get("pair_d") == ["sincos"]
    lines_403 = [
        f"g++ -O2 -S ({compiler_version()}): sinf(x) and cosf(x) compile to {calls.get('pair_f')}, "
        f"sin(x) and cos(x) to {calls.get('pair_d')}: "
        + ("the pair is already one sincos call." if merged else "NOT merged."),
        "HLSL, CUDA and Metal speeds are not measurable here (no such GPU or compiler): no gain is claimed.",
    ]
    study = [
        {"rule": "NT402", "title": "Snapping to 8 directions without an angle", "command": command,
         "lines": lines_402, "data": {"vectors": n, "rounds": rounds, "agreement": agreement, "speed": speed,
                                      "lengths": lengths}},
        {"rule": "NT403", "title": "g++ already merges sin/cos pairs", "command": command,
         "lines": lines_403, "data": {"calls": calls, "merged": merged}},
    ]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(study, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    sys.exit(main())
