"""Knowledge inferred from the code under check (linter/summaries.py): a project's wrappers and
macros, in its own file and across the files of one run, and named in the configuration."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from notrig.linter.languages import LANGUAGES
from notrig.linter.rule import FileContext
from notrig.linter.runner import analyze
from notrig.linter.summaries import FunctionsOption, expansion_problem, summarize
from tools import notrig_command


def _summaries(language: str, src: str) -> dict[str, str]:
    lang = LANGUAGES[language]
    data = src.encode()
    ctx = FileContext(lang, data, lang.parser().parse(data), path="x")
    return {s.name: s.expands for s in ctx.summaries.values()}


@pytest.mark.parametrize(
    "language, src, name, expands",
    [
        ("c", "float my_sin(float x) { return sinf(x); }", "my_sin", "sin($0)"),
        ("cpp", "inline double my_acos(const double& x) { return std::acos(x); }", "my_acos", "acos($0)"),
        ("c", "float safe_acos(float x) { float y = fminf(fmaxf(x, -1.0f), 1.0f); return acosf(y); }",
         "safe_acos", "acos(clamp($0, -1, 1))"),
        ("c", "#define ACOS(x) acosf(x)", "ACOS", "acos($0)"),
        ("c", "#define COS cosf", "COS", "cos($0)"),
        ("c", "#define DEG2RAD(d) ((d) * M_PI / 180.0)", "DEG2RAD", "(($0) * (pi)) / (180)"),
        ("glsl", "float angle_between(vec3 a, vec3 b) { return acos(dot(a, b)); }", "angle_between",
         "acos(dot($0, $1))"),
        # A wrapper of a wrapper: summarized in a second round.
        ("c", "float s1(float x) { return sinf(x); }\nfloat s2(float x) { return s1(x); }", "s2", "sin($0)"),
    ],
)
def test_wrappers_are_summarized(language: str, src: str, name: str, expands: str) -> None:
    assert _summaries(language, src).get(name) == expands


@pytest.mark.parametrize(
    "src",
    [
        "float noisy(float x) { log_value(x); return sinf(x); }",  # a statement with an effect
        "float out_param(float *x) { return sinf(*x); }",  # a pointer parameter
        "float bump(float& x) { return sinf(x += 1.0f); }",  # writes its argument
        "float twice(float x) { return 2.0f * x; }",  # arithmetic says nothing about trigonometry
        "float unknown(float x) { return frobnicate(x); }",
    ],
)
def test_functions_that_are_not_pure_wrappers_are_not(src: str) -> None:
    assert _summaries("cpp", src) == {}


def _fixes(language: str, src: str) -> dict[str, str]:
    lang = LANGUAGES[language]
    data = src.encode()
    result = analyze(data, lang, frozenset({"NT101", "NT102", "NT104", "NT301"}), path="x")
    return {data[f.start:f.end].decode(): (f.fix.edits[0].content if f.fix and f.fix.edits else "")
            for f in result.findings}


def test_a_wrapper_in_the_same_file_is_read_through_and_its_spelling_kept() -> None:
    src = ("#include <math.h>\nstatic inline float my_sin(float x) { return sinf(x); }\n"
           "static inline float my_acos(float x) { return acosf(x); }\n"
           "float f(float c) { return my_sin(my_acos(c)); }\n")
    assert _fixes("c", src) == {"my_sin(my_acos(c))": "sqrtf((1 - c) * (1 + c))"}


def test_a_macro_constant_folds_into_a_threshold() -> None:
    src = "#define DEG2RAD(x) ((x) * M_PI / 180.0)\nint h(float d) { return acosf(d) < DEG2RAD(30.0); }\n"
    assert _fixes("c", src) == {"acosf(d) < DEG2RAD(30.0)": "d > 0.8660254f"}


def test_the_configuration_names_functions() -> None:
    option = FunctionsOption.from_config({"my_sin": "sin($0)", "my_acos": "acos(clamp($0, -1, 1))"})
    lang = LANGUAGES["c"]
    data = b"float f(float c) { return my_sin(my_acos(c)); }\n"
    result = analyze(data, lang, frozenset({"NT102"}), path="x", rule_options=(("functions", option),))
    (finding,) = result.findings
    assert finding.fix is not None and finding.fix.applicability.value == "unsafe"  # my_acos clamps


@pytest.mark.parametrize(
    "value, message",
    [
        ({"f": "sine($0)"}, "not a canonical function"),
        ({"f": "sin(x)"}, r"only \$0"),
        ({"f": "sin(2)"}, "reads none of the arguments"),
        ({"f": 3}, "must be a string"),
        ({"1f": "sin($0)"}, "not a function name"),
        (["f"], "must be a table"),
    ],
)
def test_configured_functions_are_checked(value: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        FunctionsOption.from_config(value)


def test_expansion_problem_accepts_a_meaning() -> None:
    assert expansion_problem("acos(clamp($0, -1, 1))") == ""


def _run(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*notrig_command(), *args], capture_output=True, text=True, cwd=cwd, timeout=120)


def test_a_wrapper_in_another_file_of_the_run(tmp_path: Path) -> None:
    (tmp_path / "mathx.h").write_text("#include <math.h>\nstatic inline float my_sin(float x) { return sinf(x); }\n"
                                      "static inline float my_acos(float x) { return acosf(x); }\n")
    (tmp_path / "use.c").write_text('#include "mathx.h"\nfloat f(float c) { return my_sin(my_acos(c)); }\n')
    for cache in (("--no-cache",), ()):  # without a cache, then a cold and a warm cached run
        for _ in range(2 if cache == () else 1):
            proc = _run("check", *cache, "--output-format", "json", ".", cwd=tmp_path)
            found = [(f["filename"].split("/")[-1], f["code"]) for f in json.loads(proc.stdout)]
            assert found == [("use.c", "NT102")], proc.stderr
    # The wrapper changes: the caller's finding follows (the summary is part of its cache key).
    (tmp_path / "mathx.h").write_text("#include <math.h>\nstatic inline float my_sin(float x) { return cosf(x); }\n"
                                      "static inline float my_acos(float x) { return acosf(x); }\n")
    proc = _run("check", "--output-format", "json", ".", cwd=tmp_path)
    assert [f["code"] for f in json.loads(proc.stdout)] == ["NT101"], proc.stderr
    proc = _run("check", "--fix", ".", cwd=tmp_path)
    assert (tmp_path / "use.c").read_text() == '#include "mathx.h"\nfloat f(float c) { return c; }\n', proc.stderr


def test_two_files_that_disagree_about_a_name_give_it_to_neither(tmp_path: Path) -> None:
    (tmp_path / "a.h").write_text("static inline float w(float x) { return sinf(x); }\n")
    (tmp_path / "b.h").write_text("static inline float w(float x) { return cosf(x); }\n")
    (tmp_path / "use.c").write_text("float f(float c) { return w(acosf(c)); }\n")
    proc = _run("check", "--no-cache", "--output-format", "json", "use.c", "a.h", "b.h", cwd=tmp_path)
    assert json.loads(proc.stdout) == [], proc.stderr


def test_summarize_reports_where_it_found_each() -> None:
    lang = LANGUAGES["c"]
    data = b"\n\nfloat my_sin(float x) { return sinf(x); }\n"
    ctx = FileContext(lang, data, lang.parser().parse(data), path="lib.h")
    (summary,) = summarize(ctx, "lib.h")
    assert summary.origin == "lib.h:3"


def test_the_second_round_checks_again_only_files_a_summary_can_change(tmp_path: Path) -> None:
    from notrig.linter.runner import CheckOptions, check, _callers_of_run_summaries
    from notrig.rules import RULES

    (tmp_path / "lib.h").write_text("static inline float maxi(float a, float b) { return fmaxf(a, b); }\n"
                                    "static inline float my_acos(float x) { return acosf(x); }\n")
    # Calls maxi only: the prefilter passes it over with maxi's summary too (max is no rule's need).
    (tmp_path / "quiet.c").write_text("float f(float a) { return maxi(a, 0.0f); }\n")
    # Calls a trig function: parsed in the first round, which looked maxi up: its summary may
    # change the findings.
    (tmp_path / "trig.c").write_text("float g(float a) { return acosf(maxi(a, 0.0f)); }\n")
    # Parsed in the first round, which looked up no callee spelled as a summary's name (the
    # project's names are looked up as written: `other::maxi` is not `maxi`): the second round
    # would run as the first ran.
    (tmp_path / "untouched.cpp").write_text("float u(float a) { return std::acos(a); }\n"
                                            "float v(float a, float b) { return other::maxi(a, b); }\n")
    # Calls my_acos only: not parsed in the first round, parsed once my_acos is known to be acos.
    (tmp_path / "only_wrapped.c").write_text("float k(float c) { return my_acos(c); }\n")
    options = CheckOptions(frozenset(r.code for r in RULES if r.default_enabled))
    tasks = [(str(tmp_path / n), "cpp" if n.endswith(".cpp") else "c", options)
             for n in ("lib.h", "only_wrapped.c", "quiet.c", "trig.c", "untouched.cpp")]
    results = list(check(tasks, 1))
    assert [r.parsed for r in results] == [True, False, False, True, True]
    again = [Path(path).name for path, _, _ in _callers_of_run_summaries(tasks, results)]
    assert again == ["only_wrapped.c", "trig.c"]
    for result in results:
        result.parsed = result.asked = None  # as a cache hit has them: decided from the bytes again
    again = [Path(path).name for path, _, _ in _callers_of_run_summaries(tasks, results)]
    assert again == ["only_wrapped.c", "trig.c", "untouched.cpp"]


def test_a_parsed_file_whose_finding_needs_a_wrapper_of_another_file(tmp_path: Path) -> None:
    (tmp_path / "lib.h").write_text("static inline float my_acos(float x) { return acosf(x); }\n")
    (tmp_path / "use.c").write_text("float f(float c) { return cosf(my_acos(c)) + sinf(c); }\n")
    proc = _run("check", "--no-cache", "--output-format", "json", ".", cwd=tmp_path)
    assert [(f["filename"].split("/")[-1], f["code"]) for f in json.loads(proc.stdout)] == [("use.c", "NT101")], \
        proc.stderr
