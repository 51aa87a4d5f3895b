"""Every fixture compiled and run before and after `notrig check --fix --unsafe-fixes`.

The real notrig rewrites a copy of each fixture; every function whose text the fix changed is
called on the same sampled inputs in both versions (C/C++/CUDA natively, GLSL and HLSL as
compute shaders on Mesa's llvmpipe) and the results must agree within the rule's bound
(verify/execute.py: RUN_BOUNDS natively, LLVMPIPE_BOUNDS on llvmpipe; verify/values.py says
how agreement is measured). A changed function the harness cannot call fails the test: what
notrig writes must have run. legitimate/ignore_file fixtures must come out unchanged.
NOTRIG_VERIFY_FULL=1 runs 10^5 points per function instead of 2000.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tools import missing, notrig_command, require_tool
from verify import execute, gpu, native
from verify.values import EPS, Column, compare
from verify.widen import widen_source

TOOLS = {
    "c": ["gcc"],
    "cpp": ["g++"],
    "cuda": ["g++"],
    "glsl": ["glslangValidator"],
    "hlsl": ["glslangValidator", "spirv-cross"],
}


def fixture_params() -> list[object]:
    params = []
    for path, language in execute.fixture_sources((*execute.RUN_LANGUAGES, "metal")):
        marks = []
        if language in execute.NO_COMPILER:
            marks = [pytest.mark.skip(reason=execute.NO_COMPILER[language])]
        params.append(pytest.param(path, language, id=f"{language}/{path.name}", marks=marks))
    return params


@pytest.mark.parametrize(("path", "language"), fixture_params())
def test_fixed_fixture_runs_like_the_original(path: Path, language: str, tmp_path: Path) -> None:
    for name in TOOLS[language]:
        require_tool(name)
    try:
        report = execute.run_fixture(path, language, tmp_path, notrig_command())
    except native.ToolMissing as error:
        missing(str(error))
    print(report.describe())
    assert report.fixed_matches_expected is not False, (
        f"notrig's fix of {report.fixture} differs from {path.name}.fixed (scripts/update-fixtures)"
    )
    if report.unchanged_required:
        assert not report.changed, f"{report.fixture} must not change, but the fix changed {report.changed}"
        return
    assert not report.not_run, "changed functions that were not run:\n" + "\n".join(report.not_run)
    assert not report.failures, report.describe()


def test_fixture_set_is_not_empty() -> None:
    """Each language with a runner has fixtures, so its run tests cannot vanish."""
    languages = {language for _, language in execute.fixture_sources()}
    assert languages == set(execute.RUN_LANGUAGES)


# --- the agreement measure itself, on values whose answer is known ----------------------


def column(values: list[float], eps: float = EPS["float"]) -> Column:
    return Column(np.array(values, dtype=np.longdouble), eps)


def test_a_last_bit_difference_is_one_eps() -> None:
    a = column([0.5, 1.0])
    b = column([0.5, 1.0 + EPS["float"]])
    assert compare([a], [b]).max_error_eps == pytest.approx(1.0)


def test_a_wrong_value_is_far_beyond_any_bound() -> None:
    agreement = compare([column([0.25])], [column([0.75])], bound=64)
    assert agreement.max_error_eps > 1e5
    assert agreement.worst_point == 0


def test_nan_before_is_skipped_but_nan_after_fails() -> None:
    skipped = compare([column([float("nan"), 0.5])], [column([0.3, 0.5])])
    assert skipped.nan_skipped == 1 and skipped.max_error_eps == 0
    became_nan = compare([column([0.5])], [column([float("nan")])])
    assert became_nan.max_error_eps == float("inf")


def test_both_beyond_the_pole_agree_whatever_the_sign() -> None:
    # tanf(acosf(0)) is -2.3e7 (the float nearest pi/2 lies above it); the rewrite is +inf.
    agreement = compare([column([-22877334.0])], [column([float("inf")])])
    assert agreement.poles == 1 and agreement.max_error_eps == 0


def test_documented_nan_is_allowed_only_where_marked() -> None:
    a, b = column([0.0, 0.0]), column([float("nan"), float("nan")])
    agreement = compare([a], [b], allow_nan=np.array([True, False]))
    assert agreement.allowed_nan == 1 and agreement.max_error_eps == float("inf")


def test_a_rewrite_closer_to_the_wide_reference_agrees() -> None:
    # tan(atan(x)) for x = 982.6654568363717 is ...2716 in double: 459 eps off the exact x,
    # which the rewrite returns; the long double evaluation of the original says so.
    a = column([982.6654568362716], EPS["double"])
    b = column([982.6654568363717], EPS["double"])
    wide = column([982.66545683637170], EPS["long double"])
    assert compare([a], [b]).max_error_eps > 400
    agreement = compare([a], [b], bound=4, reference=[wide])
    assert agreement.max_error_eps <= 4 and agreement.closer == 1
    # A rewrite that moved away from the reference is still measured against a.
    away = column([982.6654568365717], EPS["double"])
    assert compare([a], [away], bound=4, reference=[wide]).max_error_eps > 400


def test_without_a_reference_the_angle_scale_applies() -> None:
    # Near tan's pole an absolute angle error of eps becomes a^2 eps.
    a, b = column([3000.0]), column([3000.0 + 3000.0**2 * EPS["float"]])
    assert compare([a], [b]).max_error_eps > 1000
    assert compare([a], [b], angle_scale=np.array([0.5])).max_error_eps <= 1


def test_widened_source_keeps_long_double_and_literals_deduce_one_type() -> None:
    source = "long double f(float x, double y) { return std::clamp(x, -1.0f, 1.0f) + y * 2.0; }"
    wide = widen_source(source, "cpp")
    assert wide == "nt_wide f(nt_wide x, nt_wide y) { return std::clamp(x, -1.0L, 1.0L) + y * 2.0L; }"


def test_shader_harness_uses_free_bindings() -> None:
    source = "#version 450\nlayout(std430, binding = 3) buffer B { float d[]; };\nlayout(local_size_x = 8) in;\nvoid main() {}\n"
    text, b_in, b_out = gpu.glsl_harness(source, [])
    assert (b_in, b_out) == (4, 5)
    assert "void nt_fixture_main()" in text and gpu.local_size_x(text) == 8
