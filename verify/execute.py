"""The fixtures compiled and run, before and after `notrig check --fix --unsafe-fixes`.

For one fixture: copy it twice into a work folder, run the real `notrig` on one copy with
every fix applied, and find (tree-sitter, notrig's own grammars) the functions whose text the
fix changed. Each of those is called on the same sampled inputs in both versions — natively
for C, C++ and CUDA-as-C++ (verify/native.py), as a compute shader on Mesa's llvmpipe for GLSL
and for HLSL through SPIR-V and spirv-cross (verify/gpu.py) — and the two results must agree
within the bound of the rule that rewrote it (values.compare says how agreement is measured).
A changed function the harness cannot call is a failure, never a silent skip: what the fix
wrote must have run. Fixtures that must not change (legitimate, ignore_file) are checked for
that instead. Metal has no compiler here: its fixtures are parsed only (tests elsewhere).

`measure()` gives the lead the figures per (rule, language) for rules/measured.json.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import sys
import zlib
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from notrig.linter.languages import LANGUAGES, language_for_path
from verify import gpu, native
from verify.functions import Function, SourceOutline, outline_file
from verify.values import Agreement, Column, compare

REPO = Path(__file__).resolve().parent.parent
FIXTURES = REPO / "fixtures"
REFERENCE = REPO / "rules" / "reference"
RUN_LANGUAGES = ("c", "cpp", "cuda", "glsl", "hlsl")
NO_COMPILER = {"metal": "no Metal compiler exists on Linux: Metal fixtures are parse-checked only"}

# Every rule has its bound written out below, one per backend, or is listed in NO_RUN_BOUND
# with the reason it needs none: a rule in neither table, or whose bound is still TODO, fails
# `_bound` (and so any run of a function it changed) and tests/test_verify_coverage.py, with
# what to do. A missing bound never defaults to another rule's. scripts/new-rule writes a new
# rule's bounds as TODO, above the `new-rule` marker after the last of them.
TODO = "TODO"
# Agreement bound per rule, in eps of the result type relative to max(1, |before|), once what
# the original is off by itself is accounted for (values.compare: natively against the original
# widened to long double). Set a bit above the maximum measured over every fixture and
# language with NOTRIG_VERIFY_FULL=1 (see measure()); a rewrite past it is a regression.
# Measured, 10^5 points per function (gcc/g++ 12 -O2, glibc 2.36, x86-64), max over C, C++ and
# CUDA-as-C++: NT101 2.12, NT102 5.24, NT103 4.00, NT104 1.91 (the CUDA kernels, which sum
# several rewritten helpers, give the largest).
RUN_BOUNDS: dict[str, float | str] = {"NT101": 4.0, "NT102": 8.0, "NT103": 8.0, "NT104": 4.0}  # C, C++, CUDA
# The angle rules, measured the same way at 10^5 points (max over C, C++, CUDA):
# - NT301 rewrites a comparison: the results are 0 or 1, and where the operand is clamped they
#   agreed at every point (0 eps); any disagreement is 1/eps, so the bound says "none". The
#   dot of normalized vectors is held to its own bound below (ILL_CONDITIONED).
# - NT302 is an accuracy rule: the rewrite is the more accurate one, so the difference is the
#   original's own error, which no long double run shows (the fixtures' glm/Eigen float vectors
#   stay float when widened). acos loses sqrt(2*k*eps/2) rad at a dot k ulps below 1: the
#   catalog's 6.9e-4 rad (k = 4) is 5.8e3 float eps. Measured 4.07e3 (cpp planar, cuda between).
# - NT203: turned by the angle of d near +-pi, sin(atan2(d)) keeps only the absolute error of
#   the rounded angle (ulp(pi) = 2.4e-7), which |p| (up to 1e3 in the sample) multiplies in
#   the rotated vector. Measured 89.4 eps (c turned_y, against long double); cpp/nt203.cpp has
#   no long double build (its glm headers do not widen) and is judged by the angle scale:
#   3.75 eps there, 968 eps plain (checked at that worst point: 0.33447596 exact and
#   rewritten, 0.33455247 original, so the difference is the original's error).
RUN_BOUNDS.update({"NT203": 256.0, "NT301": 1.0, "NT302": 8192.0})
# NT401 (a recurrence, not an expression: rules/studies/loops.json): each rotated value drifts
# at most 17 eps (float32; 15 in float64) from the exact one when re-seeded every 64 steps (the
# default), over the naive sin/cos's own 3.5; an accumulator phase (`t += dt`) adds the float
# rounding of t over the up to 64 steps between re-seeds, which the original shares and the
# long double reference does not. Measured, 10^5 points: max 47.4 (C accumulator), C++ 39.5,
# CUDA 18.6; the fixtures' results are means of non-cancelling terms, so that is the per-value
# figure.
RUN_BOUNDS.update({"NT401": 64.0})
# NT201/NT202 (rotations from two vectors): the original's own error near parallel vectors sets
# the bound. acos of a dot within eps of 1 is off by up to sqrt(2 eps) = 4.9e-4 rad, which is
# sqrt(2 / eps) = 4096 float eps of a turned point, and the rewrite has no such error (near
# anti-parallel both are limited by the axis a×b, whose rounding is eps / |a×b|). Measured,
# 10^5 points, max over the C++ and CUDA fixtures: with the long double reference (plain
# structs) NT201 470, NT202 1970 eps; glm and Eigen (their templates take no long double: no
# reference) NT201 3500, NT202 3750 eps, at points where the original returned the identity for
# an angle of 5e-4 rad. Twice sqrt(2 / eps):
RUN_BOUNDS.update({"NT201": 8192.0, "NT202": 8192.0})
# NT402 (snap8 of v as it is, the reference's length-free ratio form): max 5.27 eps, c/nt402.c
# snap_dir, whose original steps by the six-digit 0.785398 and so puts the 180-degree direction
# 6.5e-7 rad off; 1.5 elsewhere (0.167 in double), 10^5 points; the origin agrees natively
# (atan2(0, 0) = 0 and snap8(0, 0) both give (1, 0)). One snap8 point of the 10^5 lies on a
# sector boundary (cuda snapped_sum) and the snap4 functions' ties: ILL_CONDITIONED below. NT403: 0 eps (sincos computes what sin and cos
# compute), C++ and CUDA-as-C++ (C gets no fix).
RUN_BOUNDS.update({"NT402": 8.0, "NT403": 1.0})
# On llvmpipe the original is far from exact by itself: Mesa's acos/asin/atan are
# approximations good to about 1e-4 relative, and no wider type has trig functions there to
# show where the exact answer lies, so these bounds are what that error makes necessary.
# Measured, 10^5 points (Mesa llvmpipe, LLVM 15), max over GLSL and HLSL: NT101 2500,
# NT102 5573, NT103 1528, NT104 5281 eps.
LLVMPIPE_BOUNDS: dict[str, float | str] = {"NT101": 4096.0, "NT102": 8192.0, "NT103": 2048.0, "NT104": 8192.0}
# Angle rules on llvmpipe, measured at 10^5 points: NT203 41.5 eps (Mesa's atan/sin/cos against
# normalize); NT302 4.48e3 (the original's acos error, as natively). NT301: Mesa's acos is
# good to about 1e-4 rad, so for operands within about 1e-4 of cos(T) the original's answer is
# wrong and the rewrite's right (glsl wide: c = -0.17361 against cos(100 deg) = -0.17365), and
# a normalized dot that rounds past 1 makes acos NaN (glsl aligned): each is one flipped 0/1,
# 2^23 eps, the most a comparison can differ by. Flips seen: 4 of 6 functions, 1-2 each.
LLVMPIPE_BOUNDS.update({"NT203": 128.0, "NT301": 2.0**23, "NT302": 8192.0})
# NT401 on llvmpipe (its sin/cos are good to a few eps; no wider reference): measured max 52
# (GLSL accumulator, the float phase's own rounding as above), HLSL 36.8, circles 14.5, the
# block-re-seeded loops 3.8.
LLVMPIPE_BOUNDS.update({"NT401": 64.0})
# NT201/NT202 as natively (sqrt(2 / eps) = 4096 eps from the original's acos near parallel
# vectors, Mesa's acos being no better there). Measured, 10^5 points, max over GLSL and HLSL:
# NT201 4090, NT202 4030 eps.
LLVMPIPE_BOUNDS.update({"NT201": 8192.0, "NT202": 8192.0})
# NT402 (snap8): max 0.733 eps, GLSL and HLSL, at every point but the origin (ILL_CONDITIONED
# below); NT403: 0 eps (HLSL).
LLVMPIPE_BOUNDS.update({"NT402": 8.0, "NT403": 1.0})
# Rules whose fixes change no computed value, so that they need no agreement bound of their
# own: a function only they changed is held to NO_RULE_BOUND.
NO_RUN_BOUND: dict[str, str] = {
    "NT204": "display-only: its fix is shown, never written, so no function changes",
    "NT303": "display-only: its fix is shown, never written, so no function changes",
    "NT900": "removes a suppression comment: no arithmetic changes",
}
# A function changed by no rule that computes anything (NO_RUN_BOUND's, or a dead declaration
# removed): it must agree as closely as the strictest rule's (NT301, NT403: 1 eps).
NO_RULE_BOUND = 1.0
# new-rule: scripts/new-rule writes the TODO bounds of a new rule above this line.
# Where both results are this large they are both at the pole. Natively 1/eps (the default);
# on llvmpipe the inaccurate angle smears a pole over |a| > 1/sqrt(eps) (tan(2*atan(1)) is
# 1.5e5 there, not 1e7).
POLE = {"native": None, "llvmpipe": float(2.0 ** 11.5)}
NAN_AT_ORIGIN = frozenset({"NT103", "NT203"})
# Rules whose rewrites of an atan2 angle's multiples and sums have the same documented origin
# (rules/forms.py: `sin(2 * atan2($y, $x))`, `cos(atan2($y, $x) - atan2($w, $z))`): forgiven
# only in a function that calls atan2 (or GLSL's two-argument atan) itself or through a callee.
NAN_AT_ATAN2_ORIGIN = frozenset({"NT104"})
# Functions whose original is so ill-conditioned that the rule's bound cannot hold, by a factor
# the harness cannot see from the values (not a^2, not an input): each gets its own bound in
# eps, with the reason. They still run and are reported.
_HALF = 0.5 / 2.0**-23  # a relative difference of 50%, in float eps
ILL_CONDITIONED: dict[tuple[str, str], tuple[float, str]] = {
    ("c/nt103.c", "divided"): (
        128.0,
        "r / tan(atan2(y, x)) with theta near pi amplifies the angle's error by cot^2 (7e10 at "
        "y/x = 4e-6): even the long double reference is 260 eps (double) off there; measured 91",
    ),
    ("hlsl/nt102.hlsl", "divided"): (
        _HALF,
        "a / tan(asin(x)) for tiny x: llvmpipe's asin is off by about 8e-8 absolute there, so at "
        "x = 1.5e-7 the original gives -0.656 where the exact value (and the rewrite) is -1.012",
    ),
    ("hlsl/nt102.hlsl", "main"): (_HALF, "sums divided(), above, into d[8]"),
    ("cpp/nt301.cpp", "parallel"): (
        2.0**23,
        "acos of the dot of two normalized float vectors is NaN where the dot rounds past 1 (nearly "
        "parallel inputs): the original says false (0) there, the rewrite true (1), the documented "
        "improvement; one flipped 0/1 is 2^23 eps (measured once in 10^5 points)",
    ),
    ("cpp/nt302.cpp", "eigen_double"): (
        2.0**28,
        "the double original's acos error at a dot k ulps below 1 is sqrt(k*eps) rad = 1.5e-8*sqrt(k), "
        "6.7e7*sqrt(k) double eps, which the rewrite does not have (measured 1.15e5 against the "
        "long double reference, 6.7e6 plain)",
    ),
}
# NT402, snap4: on a diagonal (x = y = ±1, ±0.5 among the exact points, and the clusters near
# ±1, where |x| and |y| differ by an ulp or two) `round` of the angle and snap4 break the tie
# differently (away from 0 / to the x axis), and on llvmpipe at the origin too: a whole
# direction apart, at most 4 in absolute terms as the fixtures weigh the components. Measured,
# 10^5 points per function, points more than 4 eps apart (all of them ties): c quarter 35,
# cpp snap_quarter 34, glsl quarter 15, hlsl snap_quarter 21; the others within 4 eps.
_WRONG_DIRECTION = 4.5 / 2.0**-23
_TIES = "snap4 breaks ties on the diagonals differently from round() of the angle: 15-35 of 10^5 points, measured above"
ILL_CONDITIONED.update({
    ("c/nt402.c", "quarter"): (_WRONG_DIRECTION, _TIES),
    ("cpp/nt402.cpp", "snap_quarter"): (_WRONG_DIRECTION, _TIES),
    ("glsl/nt402.comp", "quarter"): (_WRONG_DIRECTION, _TIES),
    ("hlsl/nt402.hlsl", "snap_quarter"): (_WRONG_DIRECTION, _TIES),
})
# NT402, snap8, 10^5 points each (NOTRIG_VERIFY_FULL=1). Natively one point on a sector
# boundary: cuda snapped_sum at (x, y) = (-0.41417014, 0.99989519) in float, |x|/|y| 1.3e-8
# below tan(pi/8), so the exact nearest direction is +y; the fix gives +y (2.0), atan2f and
# roundf of the original the diagonal (0.707). Every other point within 1.5 eps. On llvmpipe at
# the origin (the exact point (0, 0)) the original is undefined: GLSL/HLSL atan(0, 0) gives
# (-sqrt(1/2), sqrt(1/2)) there and normalize(0) NaN, where snap8 gives (1, 0) (as C's
# atan2(0, 0) = 0 does) and a diagonal for NaN; every other point within 0.733 eps.
_BOUNDARY = ("a vector on a sector boundary snaps by atan2's rounding in the original and by the ratio test in the "
             "fix: 1 of 10^5 points, where the fix gives the exact nearest direction, measured above")
_ORIGIN = ("atan(0, 0) and normalize(0) are undefined in GLSL/HLSL (llvmpipe: a diagonal), snap8 gives (1, 0) "
           "there: the origin only, 0.733 eps elsewhere, measured above")
ILL_CONDITIONED.update({
    ("cuda/nt402.cu", "snapped_sum"): (_WRONG_DIRECTION, _BOUNDARY),
    ("glsl/nt402.comp", "snap_dir"): (_WRONG_DIRECTION, _ORIGIN),
    ("glsl/nt402.comp", "snap_unit"): (_WRONG_DIRECTION, _ORIGIN),
    ("hlsl/nt402.hlsl", "snap_dir"): (_WRONG_DIRECTION, _ORIGIN),
})
# NT302's unit form, `acos(dot(a, b))` of vectors the code assumes unit: its unsafe fix gives the
# angle for any lengths, where the original is that angle only for unit vectors, and these
# functions take raw vectors (the sampled inputs are not unit). The fix's stated reason is that
# precondition; the run shows the functions compile and run, not that they agree off it.
_ASSUMES_UNIT = ("NT302's unit form: the original is the angle only for unit vectors, which the sampled inputs are "
                 "not; the fix gives the true angle for any lengths (its stated reason)")
ILL_CONDITIONED.update({
    ("cpp/nt301.cpp", "angle"): (math.inf, _ASSUMES_UNIT),
    ("glsl/nt301.comp", "angle"): (math.inf, _ASSUMES_UNIT),
    ("glsl/nt201.comp", "angle_stored"): (math.inf, _ASSUMES_UNIT),
})
# Fixtures whose whole point is that nothing changes.
MUST_NOT_CHANGE = ("legitimate", "ignore_file")

POINTS = 2_000  # per function in the default run
POINTS_FULL = 100_000  # NOTRIG_VERIFY_FULL=1
# A shader's own main reads and writes its buffers in place: one dispatch per point.
ENTRY_POINTS = 256
ENTRY_POINTS_FULL = 4_096
EXACT_POINTS = (1.0, -1.0, 0.5, -0.5, 0.0)
NOTRIG_TIMEOUT_S = 120


def full_run() -> bool:
    return os.environ.get("NOTRIG_VERIFY_FULL", "") == "1"


def default_notrig() -> list[str]:
    """The `notrig` console script of this interpreter's environment, else `python -m notrig`."""
    beside = Path(sys.executable).parent / "notrig"
    if beside.is_file() and os.access(beside, os.X_OK):
        return [str(beside)]
    return [sys.executable, "-m", "notrig"]


# --- inputs -----------------------------------------------------------------------------


def _log_uniform(rng: np.random.Generator, low: float, high: float, count: int) -> np.ndarray:
    return np.exp(rng.uniform(np.log(low), np.log(high), count))


def sample_column(count: int, rng: np.random.Generator) -> np.ndarray:
    """One scalar input: a few exact points, then equal parts uniform in [-1, 1], clustered
    at +-1 (1 - u, u log-uniform in [1e-7, 1e-1]), near 0, and wide magnitudes (1e-3..1e3),
    each with both signs; shuffled so the parameters of one function mix the kinds."""
    exact = np.array(EXACT_POINTS[: min(count, len(EXACT_POINTS))])
    rest = count - len(exact)
    parts = [rest // 4 + (1 if k < rest % 4 else 0) for k in range(4)]
    sign = lambda n: rng.choice([-1.0, 1.0], n)  # noqa: E731
    drawn = np.concatenate([
        rng.uniform(-1.0, 1.0, parts[0]),
        sign(parts[1]) * (1.0 - _log_uniform(rng, 1e-7, 1e-1, parts[1])),
        sign(parts[2]) * _log_uniform(rng, 1e-7, 1e-1, parts[2]),
        sign(parts[3]) * _log_uniform(rng, 1e-3, 1e3, parts[3]),
    ])  # fmt: skip
    return np.concatenate([exact, rng.permutation(drawn)])


# Edge inputs (issue 19, Proof): the points where a rewrite's domain, precision or IEEE
# behaviour shows (±1, 0 and -0, ±inf, NaN, float and double denormals, the smallest normal
# float, the neighbours of ±1 inside and just outside [-1, 1] in float and in double, ±2).
# tests/test_edge_inputs.py runs the safe fixes on them: where the original is finite, the
# rewrite must agree (values.compare skips the points where it is not; a NaN input may give a
# NaN). Magnitudes whose squares overflow float (1e30) are left out: there the original's
# dot and length overflow as well, and neither answer means anything (NT302 gives π/2 before,
# 0 or 3π/4 after, for two equal vectors, whose angle is 0).
_F32_ULP, _F64_ULP = 2.0**-23, 2.0**-52
EDGE_VALUES = (
    1.0, -1.0, 0.0, -0.0, float("inf"), float("-inf"), float("nan"),
    1e-40, -1e-40, 5e-324, -5e-324, 1.1754943508222875e-38,
    1.0 + _F32_ULP, -1.0 - _F32_ULP, 1.0 - _F32_ULP / 2, -1.0 + _F32_ULP / 2,
    1.0 + _F64_ULP, -1.0 - _F64_ULP, 1.0 - _F64_ULP / 2, -1.0 + _F64_ULP / 2,
    0.5, 2.0, -2.0,
)
_EDGE_PAIRED = (1.0, -1.0, 0.0, -0.0, float("inf"), float("-inf"), float("nan"), 1e-40, 1.0 + _F32_ULP, -1.0 - _F32_ULP, 0.5)
_EDGE_OTHERS = 0.5  # the other inputs of a point that puts one input on an edge


def edge_inputs(width: int, count: int | None = None) -> np.ndarray:
    """(count, width) edge points: every column on each edge value at once, each column alone
    on each edge value (the others at 0.5), and for two or more inputs every pair of a smaller
    set in the first two columns. With `count`, exactly that many rows (repeated from the start,
    or cut): a native driver runs every function of a fixture on one number of points."""
    if width == 0:
        return np.zeros((count or 1, 0))
    rows: list[list[float]] = [[v] * width for v in EDGE_VALUES]
    if width > 1:
        for j in range(width):
            for v in EDGE_VALUES:
                row = [_EDGE_OTHERS] * width
                row[j] = v
                rows.append(row)
        for a in _EDGE_PAIRED:
            for b in _EDGE_PAIRED:
                rows.append([a, b] + [_EDGE_OTHERS] * (width - 2))
    table = np.array(rows, dtype=np.float64)
    if count is None:
        return table
    return np.resize(table, (count, width))  # np.resize repeats the rows in order


def draw_inputs(count: int, width: int, key: str, edge: bool = False) -> np.ndarray:
    """The inputs of one function: sampled (sample_inputs), or the edge points (edge_inputs)."""
    return edge_inputs(width, count) if edge else sample_inputs(count, width, key)


def sample_inputs(count: int, width: int, key: str) -> np.ndarray:
    """(count, width) inputs, one column per scalar component, seeded by `key` (the fixture
    and function) so every run, before and after, sees the same points."""
    rng = np.random.default_rng(zlib.crc32(key.encode()))
    if width == 0:
        return np.zeros((count, 0))
    return np.stack([sample_column(count, rng) for _ in range(width)], axis=1)


# --- applying the fix -------------------------------------------------------------------


@dataclass(frozen=True)
class Finding:
    code: str
    row: int  # 0-based


@dataclass
class FixedCopy:
    source: Path  # the fixture under fixtures/
    language: str
    original: Path  # copies in the work folder
    fixed: Path
    findings: list[Finding]
    before: SourceOutline
    after: SourceOutline


def _notrig(notrig: Sequence[str], args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    result = subprocess.run(
        [*notrig, *args], capture_output=True, text=True, timeout=NOTRIG_TIMEOUT_S, cwd=cwd
    )
    if result.returncode not in (0, 1):  # 1 means findings; 2 is an error
        raise native.HarnessError(f"notrig {' '.join(args)} exited {result.returncode}\n{result.stderr}")
    return result


def fixture_selection(source: Path) -> list[str]:
    """The rules a fixture is checked and fixed with: those on by default, plus the rule it is
    named after when that one is off by default (nt403.c turns NT403 on; legitimate.c keeps it
    off, as users get it). scripts/update-fixtures selects the same way."""
    from notrig.rules import RULES

    named = re.match(r"nt\d+", source.name.lower())  # nt201_libs.cpp is about NT201
    own = named.group(0).upper() if named else ""
    return ["--select", ",".join(r.code for r in RULES if r.default_enabled or r.code == own)]


def fix_copy(source: Path, language: str, workdir: Path, notrig: Sequence[str], unsafe: bool = True) -> FixedCopy:
    """Copy `source` twice and let the real notrig apply every fix to the second copy (the safe
    ones only when not `unsafe`)."""
    original_dir, fixed_dir = workdir / "original", workdir / "fixed"
    original_dir.mkdir(parents=True, exist_ok=True)
    fixed_dir.mkdir(parents=True, exist_ok=True)
    original = original_dir / source.name
    fixed = fixed_dir / source.name
    shutil.copyfile(source, original)
    shutil.copyfile(source, fixed)
    selection = fixture_selection(source)
    report = _notrig(notrig, ["check", *selection, "--output-format", "json", "--exit-zero", original.name], original_dir)
    findings = [Finding(f["code"], f["location"]["row"] - 1) for f in json.loads(report.stdout or "[]")]
    levels = ["--unsafe-fixes"] if unsafe else []
    _notrig(notrig, ["check", *selection, "--fix", *levels, "--exit-zero", fixed.name], fixed_dir)
    grammar = LANGUAGES[language]
    return FixedCopy(source, language, original, fixed, findings, outline_file(original, grammar), outline_file(fixed, grammar))


def changed_functions(copy: FixedCopy) -> list[Function]:
    """Functions of the original whose text the fix changed (or removed)."""
    after = copy.after.by_name()
    return [f for f in copy.before.functions if f.name not in after or after[f.name].text != f.text]


def _called_from(function: Function, copy: FixedCopy) -> Iterator[Function]:
    """The function and every function of the original file it calls, directly or not."""
    by_plain = {f.name.split("::")[-1]: f for f in copy.before.functions}
    seen: set[str] = set()
    pending = [function]
    while pending:
        current = pending.pop()
        if current.name in seen:
            continue
        seen.add(current.name)
        yield current
        pending += [by_plain[c] for c in current.calls if c in by_plain]


def rules_of(function: Function, copy: FixedCopy) -> set[str]:
    """The rules whose findings lie in the function or in a changed function it calls: a
    kernel summing the results of rewritten helpers carries their rules' bounds."""
    return {f.code for current in _called_from(function, copy) for f in copy.findings
            if current.start_row <= f.row <= current.end_row}


_ATAN2 = re.compile(r"\batan2[fl]?\s*\(")
_ATAN = re.compile(r"\batan\s*\(")


def calls_atan2(function: Function, copy: FixedCopy) -> bool:
    """Whether the original function, or a function of the file it calls, calls atan2 (GLSL:
    atan with two arguments)."""
    return any(_ATAN2.search(f.text) or any(_two_arguments(f.text, m.end()) for m in _ATAN.finditer(f.text))
               for f in _called_from(function, copy))


def _two_arguments(code: str, start: int) -> bool:
    """Whether the call whose arguments start at `start` (after its parenthesis) has a comma at
    its own depth."""
    depth = 0
    for char in code[start:]:
        if char in "([{":
            depth += 1
        elif char in ")]}":
            if depth == 0:
                return False
            depth -= 1
        elif char == "," and depth == 0:
            return True
    return False


def rule_from_name(path: Path) -> str:
    """nt102.c -> NT102: what a fixture is about when its own findings say nothing."""
    stem = path.name.split(".")[0]
    return stem.upper() if stem.lower().startswith("nt") else ""


# --- running ----------------------------------------------------------------------------


@dataclass
class FunctionResult:
    name: str
    rules: list[str]
    bound: float
    agreement: Agreement
    worst_input: list[float] = field(default_factory=list)
    ill_conditioned: str = ""  # why the original cannot be held to an eps bound (see ILL_CONDITIONED)
    # What is wrong with the bound of one of its rules (missing, or still TODO: bound_problems):
    # the function still runs, without a bound, so that the failure shows what it measured.
    unbounded: str = ""

    @property
    def passed(self) -> bool:
        a = self.agreement
        # No compared point at all means nothing was checked (a dispatch that did not run).
        return not self.unbounded and not a.mismatched_shape and a.points > 0 and bool(a.max_error_eps <= self.bound)


@dataclass
class FixtureReport:
    fixture: str  # "c/nt101.c"
    language: str
    changed: list[str] = field(default_factory=list)
    results: list[FunctionResult] = field(default_factory=list)
    not_run: list[str] = field(default_factory=list)  # "name: why"
    unchanged_required: bool = False
    fixed_matches_expected: bool | None = None  # the fix's output against the .fixed file
    without_reference: list[str] = field(default_factory=list)  # native calls judged with no long double run

    @property
    def failures(self) -> list[FunctionResult]:
        return [r for r in self.results if not r.passed]

    def describe(self) -> str:
        lines = [f"{self.fixture}: {len(self.changed)} changed, {len(self.results)} run"]
        for r in self.results:
            a = r.agreement
            line = (
                f"  {r.name} [{','.join(r.rules)} <= {r.bound:g}{' ILL-CONDITIONED' if r.ill_conditioned else ''}]: {a.points} points, "
                f"{a.nan_skipped} NaN-skipped, {a.poles} poles, {a.closer} closer to long double, "
                f"{a.allowed_nan} origin NaN, max {a.max_error_eps:.3g} eps (plain {a.max_plain_eps:.3g})"
            )
            if r.unbounded:
                line += f" NO BOUND (the max above is the figure to bound): {r.unbounded}"
            elif a.mismatched_shape:
                line += f" SHAPE: {a.mismatched_shape}"
            elif not r.passed:
                line += (
                    f" FAIL at point {a.worst_point} input {r.worst_input} component {a.worst_column}:"
                    f" a={a.worst_a} b={a.worst_b}"
                )
            lines.append(line)
        lines += [f"  NOT RUN {n}" for n in self.not_run]
        if self.without_reference:
            lines.append(f"  no long double reference (judged by the angle scale): {', '.join(self.without_reference)}")
        return "\n".join(lines)


class MissingBound(Exception):
    """A rule changed a function but has no measured agreement bound for the backend."""


BACKENDS = {"native": ("RUN_BOUNDS", "C, C++, CUDA"), "llvmpipe": ("LLVMPIPE_BOUNDS", "GLSL, HLSL")}


def bound_problems(codes: Sequence[str], backends: Sequence[str] = tuple(BACKENDS)) -> list[str]:
    """What is wrong with the bounds of the rules `codes`: one line per rule and backend whose
    bound is missing or still TODO, saying what to do; [] when every one is explicit."""
    problems = []
    for code in codes:
        if code in NO_RUN_BOUND:
            continue
        for backend in backends:
            name, languages = BACKENDS[backend]
            value = (RUN_BOUNDS if backend == "native" else LLVMPIPE_BOUNDS).get(code)
            where = f"verify/execute.py {name} ({backend}: {languages})"
            if value == TODO:
                problems.append(
                    f"{code}: its agreement bound in {where} is still TODO: run its fixtures with "
                    f"NOTRIG_VERIFY_FULL=1 .venv/bin/python -m pytest -q -s tests/test_run_fixtures.py -k {code.lower()} "
                    f"and write a number a bit above the largest error it prints, with a comment saying what was measured"
                )
            elif not isinstance(value, (int, float)):
                problems.append(
                    f"{code}: no agreement bound in {where}, and not in NO_RUN_BOUND: add a measured one (a missing "
                    f"bound fails, it never defaults), or list the rule in NO_RUN_BOUND with why its fixes change no "
                    f"computed value"
                )
    return problems


def _bound(rules: set[str], backend: str) -> float:
    """The largest bound of the rules that changed a function. Every rule must have one, or be
    in NO_RUN_BOUND: a missing or TODO bound raises MissingBound, never defaults."""
    problems = bound_problems(sorted(rules), (backend,))
    if problems:
        raise MissingBound("\n".join(problems))
    table = RUN_BOUNDS if backend == "native" else LLVMPIPE_BOUNDS
    return max((float(table[r]) for r in rules if r not in NO_RUN_BOUND), default=NO_RULE_BOUND)


def _documented_nan(rules: set[str], points: int, atan2: bool = False) -> np.ndarray | None:
    """Where a rewrite may turn a number into NaN as the catalog documents: NT103 at the
    origin, atan2(0, 0) = 0 against y/hypot(x, y) = 0/0, and NT104's atan2 forms where the
    function calls atan2 (`atan2`). The exact points give every input the same value, which
    puts atan2's arguments at the origin ((0, 0), or (a - b, c + 1) at -1); no other point is
    forgiven."""
    if not rules & NAN_AT_ORIGIN and not (atan2 and rules & NAN_AT_ATAN2_ORIGIN):
        return None
    mask = np.zeros(points, dtype=bool)
    mask[: len(EXACT_POINTS)] = True
    return mask


def run_fixture(
    source: Path, language: str, workdir: Path, notrig: Sequence[str] | None = None, points: int | None = None,
    edge: bool = False,
) -> FixtureReport:
    """Fix a copy of `source`, run every changed function before and after, compare.

    With `edge`, only the safe fixes are applied and the functions run on the edge points
    (edge_inputs), judged plainly: relative to the original, no origin NaN forgiven, no angle
    scale (an infinite input would make any difference look small)."""
    if language in NO_COMPILER:
        raise native.ToolMissing(NO_COMPILER[language])
    notrig = list(notrig) if notrig is not None else default_notrig()
    points = points or (POINTS_FULL if full_run() else POINTS)
    entry_points = min(points, ENTRY_POINTS_FULL if full_run() else ENTRY_POINTS)
    copy = fix_copy(source, language, workdir, notrig, unsafe=not edge)
    report = FixtureReport(
        fixture=source.relative_to(FIXTURES).as_posix() if source.is_relative_to(FIXTURES) else source.name,
        language=language,
        unchanged_required=source.name.split(".")[0] in MUST_NOT_CHANGE,
    )
    expected = source.with_name(source.name + ".fixed")
    if expected.is_file():
        report.fixed_matches_expected = copy.fixed.read_bytes() == expected.read_bytes()
    changed = changed_functions(copy)
    report.changed = [f.name for f in changed]
    if not changed:
        return report
    include_dirs = [source.parent.resolve(), REFERENCE]
    if language in ("glsl", "hlsl"):
        runs = gpu.run_both(language, copy.original, copy.fixed, changed, copy.before, copy.after,
                            points, entry_points, include_dirs, workdir, str(source), edge)  # fmt: skip
    else:
        runs = _run_native_both(language, copy, changed, points, include_dirs, workdir, str(source), edge)
    backend = "llvmpipe" if language in ("glsl", "hlsl") else "native"
    for name, outcome in runs:
        if isinstance(outcome, str):
            report.not_run.append(f"{name}: {outcome}")
            continue
        before, after, inputs, wide = outcome
        if wide is not None and [len(c.values) for c in wide] != [len(c.values) for c in before]:
            wide = None
        if wide is None and backend == "native":
            report.without_reference.append(name)
        function = next(f for f in changed if name == f.name or name.startswith(f.name + "<"))
        rules = rules_of(function, copy) or {rule_from_name(source)} - {""}
        # A rule without a measured bound fails the function, never borrows another's: it runs
        # unbounded only so that the report shows the error to bound it by.
        unbounded = "\n".join(bound_problems(sorted(rules), (backend,)))
        bound = math.inf if unbounded else _bound(rules, backend)
        ill = ""
        if (report.fixture, name) in ILL_CONDITIONED:
            bound, ill = ILL_CONDITIONED[(report.fixture, name)]
        # On edge points a NaN input may give a NaN (a finite result from it, as llvmpipe's atan
        # gives 0 for NaN, is no promise a rewrite must keep); no other NaN is forgiven.
        allow_nan = np.isnan(inputs).any(axis=1) if edge and inputs.shape[1] else \
            (None if edge else _documented_nan(rules, len(inputs), calls_atan2(function, copy)))
        scale = np.max(np.abs(inputs), axis=1) if inputs.shape[1] and not edge else None
        agreement = compare(before, after, bound, POLE[backend], allow_nan, wide, scale)
        worst = [float(v) for v in inputs[agreement.worst_point]] if agreement.worst_point >= 0 else []
        report.results.append(FunctionResult(name, sorted(rules), bound, agreement, worst, ill, unbounded))
    return report


# (before, after, inputs, long double reference or None), or why it could not run.
RunOutcome = "tuple[list[Column], list[Column], np.ndarray, list[Column] | None] | str"


def _run_native_both(
    language: str, copy: FixedCopy, changed: list[Function], points: int,
    include_dirs: list[Path], workdir: Path, key: str, edge: bool = False,
) -> list[tuple[str, RunOutcome]]:  # fmt: skip
    cpp = language != "c"
    outcomes: list[tuple[str, RunOutcome]] = []
    runnable: list[native.Call] = []
    after_names = copy.after.by_name()
    for function in changed:
        if function.name not in after_names:
            outcomes.append((function.name, "the fix removed this function"))
            continue
        for call in native.calls_for(function):
            reason = native.unsupported(call, copy.before, cpp)
            if reason:
                outcomes.append((call.label, reason))
            else:
                runnable.append(call)
    if not runnable:
        return outcomes
    inputs = [draw_inputs(points, native.input_width(c, copy.before, cpp), f"{key}:{c.label}", edge) for c in runnable]
    after_calls = [native.Call(c.label, after_names[c.function.name], c.substitution) for c in runnable]
    # The three drivers compile at once: the compilers' header parsing is most of a run's time.
    with ThreadPoolExecutor(max_workers=3) as pool:
        builds = [
            pool.submit(native.build_driver, language, copy.original, runnable, copy.before, include_dirs, workdir / "run-original"),
            pool.submit(native.build_driver, language, copy.fixed, after_calls, copy.after, include_dirs, workdir / "run-fixed"),
            pool.submit(native.build_driver, language, copy.original, runnable, copy.before, include_dirs, workdir / "run-wide", True),
        ]  # fmt: skip
    before = native.run_driver(builds[0].result(), runnable, inputs)
    after = native.run_driver(builds[1].result(), after_calls, inputs)
    wide = _wide_reference(builds[2], runnable, inputs)
    outcomes += [(c.label, (b, a, x, w)) for c, b, a, x, w in zip(runnable, before, after, inputs, wide)]
    return outcomes


def _wide_reference(build: Future[Path], calls: list[native.Call], inputs: list[np.ndarray]) -> list[list[Column] | None]:
    """The original run in long double (verify/widen.py); None per call where it cannot be
    (a fixture whose widened text does not compile is judged without a reference)."""
    try:
        return list(native.run_driver(build.result(), calls, inputs))
    except native.HarnessError:
        return [None] * len(calls)


# --- the fixtures and the figures -------------------------------------------------------


def fixture_sources(languages: Sequence[str] = RUN_LANGUAGES) -> list[tuple[Path, str]]:
    """(path, language) of every fixture source in the given language folders."""
    found = []
    for language in languages:
        folder = FIXTURES / language
        if folder.is_dir():
            for path in sorted(folder.rglob("*")):
                if path.is_file() and language_for_path(path) is not None:
                    found.append((path, language))
    return found


def summarize(reports: Sequence[FixtureReport]) -> dict[tuple[str, str], dict[str, float]]:
    """Per (rule, language): how many functions and points were compared, the worst error."""
    table: dict[tuple[str, str], dict[str, float]] = {}
    for report in reports:
        for result in report.results:
            for rule in result.rules:
                if rule in NO_RUN_BOUND:  # display-only, NT900: nothing of theirs ran
                    continue
                row = table.setdefault(
                    (rule, report.language),
                    {"functions": 0, "points": 0, "max_error_eps": 0.0, "max_plain_eps": 0.0, "ill_conditioned": 0},
                )
                row["functions"] += 1
                row["points"] += result.agreement.points
                if result.ill_conditioned:  # held to a relative bound, kept out of the eps figures
                    row["ill_conditioned"] += 1
                    continue
                row["max_error_eps"] = max(row["max_error_eps"], result.agreement.max_error_eps)
                row["max_plain_eps"] = max(row["max_plain_eps"], result.agreement.max_plain_eps)
    return table


def measure(workdir: Path, notrig: Sequence[str] | None = None, points: int | None = None) -> dict[tuple[str, str], dict[str, float]]:
    """Run every runnable fixture and summarize: the figures for rules/measured.json.
    Languages whose tools are missing are left out of the table (not guessed)."""
    reports = []
    for k, (path, language) in enumerate(fixture_sources()):
        try:
            reports.append(run_fixture(path, language, workdir / f"{k}-{path.name}", notrig, points))
        except native.ToolMissing:
            continue
    return summarize(reports)
