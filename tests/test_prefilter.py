"""The byte prefilter (linter/prefilter.py): which files reach the parser.

It must pass every file a rule can fire in (a miss is a finding lost without a trace), and it
should stop the many files that only mention a trig name (`since`, `single`, `cost`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from notrig.linter import runner
from notrig.linter.languages import LANGUAGES, language_for_path
from notrig.linter.prefilter import calls, word_start
from notrig.rules import BY_CODE, RULES
from tools import FIXTURES

TRIG = frozenset((b"sin", b"cos", b"acos", b"asin", b"atan", b"atan2"))
DEFAULT = frozenset(rule.code for rule in RULES if rule.default_enabled)
SOURCES = sorted(p for p in FIXTURES.rglob("*") if p.is_file() and language_for_path(p) is not None)


@pytest.mark.parametrize("src, names", [
    (b"y = sin(x);", {b"sin"}),
    (b"y = std::sin(x);", {b"sin"}),
    (b"y = glm::cos(x);", {b"cos"}),
    (b"y = sinf(x) + cosl(x);", {b"sin", b"cos"}),
    (b"y = __sinf(x);", {b"sin"}),  # CUDA's fast intrinsic
    (b"y = sin (x);", {b"sin"}),  # GNU style
    (b"y = sin\n\t  (x);", {b"sin"}),
    (b"#define F(x) cos \\\n (x)", {b"cos"}),  # a line continuation
    (b"y = std::sin<float>(x);", {b"sin"}),
    (b"a = acos(d); b = asinf(d); c = atan2(y, x); d = atan(y, x);", {b"acos", b"asin", b"atan2", b"atan"}),
    (b"z = atan2f(y, x);", {b"atan2"}),
])
def test_calls_are_seen_in_every_spelling(src: bytes, names: set[bytes]) -> None:
    assert set(calls(src, TRIG)) == names


@pytest.mark.parametrize("src", [
    b"// since the single cost is low, use it\nint f(int x) { return x; }",
    b"using namespace std; float cosine(float); float sinh_(float);",
    b"x = isinf(y); z = basin(w); v = cosh(u); t = acosh(u);",
    b"float sin = 1.0f; float cos; float *p = &sin;",  # names, not calls
    b"std::transform(a, b, c, sinf);",  # a function passed, not called
    b"x = my_sin(y); z = Math::Sin(y);",
])
def test_mentions_are_not_calls(src: bytes) -> None:
    assert calls(src, TRIG) == {}


def test_the_word_start_test_passes_what_the_call_test_stops() -> None:
    src = b"// since the single cost is low\n"
    assert word_start(src, TRIG) and not calls(src, TRIG)


def test_a_stem_inside_a_longer_name_does_not_hide_a_later_call() -> None:
    assert calls(b"x = using_sin(a) + sin(b);", frozenset({b"sin"})) == {b"sin": 19}
    assert calls(b"x = cos(b) + acos(c);", frozenset({b"cos"})) == {b"cos": 4}  # acos is not cos
    assert calls(b"x = cos(b) + acos(c);", frozenset({b"cos", b"acos"})) == {b"cos": 4, b"acos": 13}


def wants(code: str, src: bytes) -> bool:
    return runner.prefilter(frozenset({code})).wanted(src)


def test_nt401_needs_its_call_after_a_loop_keyword() -> None:
    loop = b"void f(float *o, int n) { for (int i = 0; i < n; i++) o[i] = sinf(i * 0.1f); }"
    assert wants("NT401", loop)
    assert wants("NT401", b"void f(float *o) { int i = 0; do { o[i] = cos(i); } while (++i < 9); }")
    assert not wants("NT401", b"float f(float t) { return sinf(t); }\nint g(void) { for (;;) {} }")
    assert not wants("NT401", b"float format(float t) { return sinf(t); } /* before: while_ */")
    # NT101 has no such need: the same file is wanted for it.
    assert wants("NT101", b"float f(float t) { return cos(acos(t)); }")
    assert not wants("NT101", b"float f(float t) { return cos(t); }")


def test_a_rule_that_needs_nothing_runs_everywhere() -> None:
    from notrig.linter.prefilter import Prefilter

    assert Prefilter([BY_CODE["NT101"], _Anything()]).wanted(b"int x;")
    assert Prefilter([]).active(b"sin(x)") == []


class _Anything:
    code = "NT999"
    needs: tuple[bytes, ...] = ()
    needs_before: tuple[bytes, ...] = ()


@pytest.mark.parametrize("source", SOURCES, ids=lambda p: str(p.relative_to(FIXTURES)))
def test_no_fixture_finding_is_lost(source: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every rule run on the fixture with no prefilter finds what the prefiltered run finds."""
    language = LANGUAGES[language_for_path(source).name]  # type: ignore[union-attr]
    src = source.read_bytes()
    enabled = DEFAULT | {"NT403"}
    found = [(f.code, f.start) for f in runner.analyze(src, language, enabled, str(source)).findings]
    monkeypatch.setattr("notrig.linter.prefilter.Need.met", lambda self, src, found: True)
    unfiltered = [(f.code, f.start) for f in runner.analyze(src, language, enabled, str(source)).findings]
    assert found == unfiltered
