"""The engine without any shipped rule: canonical names, spellings, dataflow, patterns,
templates, and fixes that delete or insert code. Rules used here are defined in the test."""

from __future__ import annotations

from typing import Iterator

import pytest

from notrig.linter.fixes import Applicability, apply_edits, choose
from notrig.linter.languages import LANGUAGES, Spelling
from notrig.linter.patterns import Template
from notrig.linter.rule import FileContext, Finding, PatternRule, Rewrite, Rule
from notrig.linter.syntax import callee, iter_descendants, spell, text


def context(language: str, source: str) -> FileContext:
    lang = LANGUAGES[language]
    src = source.encode()
    return FileContext(lang, src, lang.parser().parse(src))


def calls(ctx: FileContext) -> list:
    return [n for n in iter_descendants(ctx.root) if n.type == "call_expression"]


# --- canonical names ----------------------------------------------------------------------

@pytest.mark.parametrize(
    "language, expr, name, nargs, spelling",
    [
        ("c", "acosf(x)", "acos", 1, Spelling(suffix="f")),
        ("c", "acosl(x)", "acos", 1, Spelling(suffix="l")),
        ("cpp", "std::acos(x)", "acos", 1, Spelling(prefix="std::")),
        ("cpp", "::acos(x)", "acos", 1, Spelling(prefix="::")),
        ("cpp", "glm::acos(x)", "acos", 1, Spelling(prefix="glm::")),
        ("cpp", "sycl::acos(x)", "acos", 1, Spelling(prefix="sycl::")),
        ("metal", "metal::acos(x)", "acos", 1, Spelling(prefix="metal::")),
        ("metal", "precise::acos(x)", "acos", 1, Spelling(prefix="precise::")),
        ("glsl", "atan(y, x)", "atan2", 2, Spelling()),
        ("glsl", "atan(x)", "atan", 1, Spelling()),
        ("hlsl", "atan2(y, x)", "atan2", 2, Spelling()),
        ("hlsl", "rsqrt(x)", "inversesqrt", 1, Spelling()),
        ("hlsl", "saturate(x)", "saturate", 1, Spelling()),
        ("cuda", "__sinf(x)", "sin", 1, Spelling(suffix="f", fast=True)),
        ("cpp", "a.dot(b)", "dot", 2, Spelling(method=True)),
        ("cpp", "a.cross(b)", "cross", 2, Spelling(method=True)),
        ("cpp", "a.normalized()", "normalize", 1, Spelling(method=True)),
        ("cpp", "a.norm()", "length", 1, Spelling(method=True)),
        ("cpp", "a.dotProduct(b)", "dot", 2, Spelling(method=True)),
        ("cpp", "a.normalisedCopy()", "normalize", 1, Spelling(method=True)),
        ("c", "Vector3DotProduct(a, b)", "dot", 2, Spelling()),
        ("c", "Vector3CrossProduct(a, b)", "cross", 2, Spelling()),
        ("cpp", "FVector::DotProduct(a, b)", "dot", 2, Spelling()),
        ("cpp", "XMVector3Dot(a, b)", "dot", 2, Spelling()),
        ("cpp", "glm::dot<float>(a, b)", "dot", 2, Spelling(prefix="glm::")),
    ],
)
def test_canonical_names(language: str, expr: str, name: str, nargs: int, spelling: Spelling) -> None:
    ctx = context(language, f"void f() {{ {expr}; }}")
    info = callee(calls(ctx)[0], ctx.dialect)
    assert (info.name, len(info.args), info.spelling) == (name, nargs, spelling)


def test_glsl_length_method_counts_components() -> None:
    ctx = context("glsl", "void f() { v.length(); }")
    assert callee(calls(ctx)[0], ctx.dialect).name is None
    cpp = context("cpp", "void f() { v.length(); }")
    assert callee(calls(cpp)[0], cpp.dialect).name == "length"


def test_unknown_functions_stay_unknown() -> None:
    ctx = context("cpp", "void f() { acosine(x); Foo::acos(x); my::dot(a, b); }")
    assert [callee(c, ctx.dialect).name for c in calls(ctx)] == [None, None, None]


@pytest.mark.parametrize(
    "language, name, spelling, expected",
    [
        ("c", "sqrt", Spelling(suffix="f"), "sqrtf"),
        ("c", "sqrt", Spelling(suffix="l"), "sqrtl"),
        ("cpp", "sqrt", Spelling(prefix="std::"), "std::sqrt"),
        ("cpp", "hypot", Spelling(prefix="glm::"), "std::hypot"),  # glm has no hypot
        ("cpp", "inversesqrt", Spelling(prefix="glm::"), "glm::inversesqrt"),
        ("cpp", "inversesqrt", Spelling(prefix="std::"), None),
        ("cpp", "length", Spelling(prefix="std::"), "length"),  # <cmath> has no length
        ("c", "inversesqrt", Spelling(), None),
        ("glsl", "inversesqrt", Spelling(), "inversesqrt"),
        ("hlsl", "inversesqrt", Spelling(), "rsqrt"),
        ("metal", "inversesqrt", Spelling(prefix="metal::"), "metal::rsqrt"),
        ("glsl", "hypot", Spelling(), None),
        ("glsl", "atan2", Spelling(), "atan"),
        ("cuda", "sqrt", Spelling(suffix="f", fast=True), "sqrtf"),
    ],
)
def test_spelling_back(language: str, name: str, spelling: Spelling, expected: str | None) -> None:
    assert spell(name, spelling, LANGUAGES[language].dialect) == expected


# --- dataflow -----------------------------------------------------------------------------

def _seen(language: str, body: str, params: str = "float c", prelude: str = "") -> bool:
    """Whether the last `use(a)` argument sees through `a` to the value acos gave it (or
    `Vec3(...)`): reaching definitions decide which assignment's value holds there."""
    use = "void use(float x) {}" if language in ("glsl", "hlsl") else "void use(float x);"
    ctx = context(language, f"{use}\n{prelude}\nfloat f({params}) {{\n{body}\n}}\n")
    uses = [c for c in calls(ctx) if text(c.child_by_field_name("function")) == "use"]
    ident = callee(uses[-1], ctx.dialect).args[0]
    seen = ctx.facts.see_through(ident)
    return seen is not None and any(word in text(seen.value) for word in ("acos", "Vec3"))


@pytest.mark.parametrize(
    "language, body, prelude",
    [
        ("c", "float a = acosf(c);\nuse(a);", ""),
        ("c", "const float a = acosf(c);\nuse(a);", ""),
        ("c", "float a = acosf(c);\ng(a);\nuse(a);", ""),  # C passes by value
        ("cpp", "float a = acosf(c);\ng(a);\nuse(a);", "void g(const float& r);"),
        ("cpp", "float a = acosf(c);\ng(a);\nuse(a);", "void g(float r);"),
        ("glsl", "float a = acos(c);\ng(a);\nuse(a);", "void g(in float r) {}"),
        ("c", "float a = acosf(c);\n{ float a = 2.0f; }\nuse(a);", ""),  # the shadow ended
        ("c", "float a;\na = acosf(c);\nuse(a);", ""),  # declared, then assigned
        ("c", "float a = 1.0f;\na = acosf(c);\nuse(a);", ""),  # reassigned: the last value holds
        ("c", "float a = acosf(c);\nif (c > 0.0f) { a = acosf(c); }\nuse(a);", ""),  # two that agree
        ("cpp", "float a(acosf(c));\nuse(a);", ""),  # direct initialization
        ("cpp", "float a{acosf(c)};\nuse(a);", ""),  # brace initialization
        ("c", "float b = 0.0f, a = acosf(c);\nuse(a);", ""),  # several declarators
        ("cpp", "float a = acosf(c);\nprintf(\"%f\", c);\nuse(a);", "int printf(const char*, ...);"),
    ],
)
def test_stable_locals_are_seen_through(language: str, body: str, prelude: str) -> None:
    assert _seen(language, body, prelude=prelude)


@pytest.mark.parametrize(
    "language, body, prelude",
    [
        ("c", "float a = acosf(c);\na = 1.0f;\nuse(a);", ""),
        ("c", "float a = acosf(c);\na += 1.0f;\nuse(a);", ""),
        ("c", "float a = acosf(c);\na++;\nuse(a);", ""),
        ("c", "float a = acosf(c);\n--a;\nuse(a);", ""),
        ("c", "float a = acosf(c);\nfloat *p = &a;\nuse(a);", ""),
        ("c", "float a = acosf(c);\nif (c > 0.0f) { a = 1.0f; }\nuse(a);", ""),  # two that disagree
        ("c", "float a = acosf(c);\nfor (int i = 0; i < 3; ++i) { use(a); a = 0.5f; }", ""),  # the back edge
        ("c", "float a;\n#ifdef X\na = acosf(c);\n#else\na = asinf(c);\n#endif\nuse(a);", ""),
        ("c", "#ifdef X\nfloat a = acosf(c);\n#else\nfloat a = acosf(c) + 1.0f;\n#endif\nuse(a);", ""),
        ("c", "float a = acosf(c);\nfloat *p = &c;\n*p = 2.0f;\nuse(a);", ""),  # written through a pointer
        ("c", "float a = acosf(c);\nc = 0.5f;\nuse(a);", ""),  # what it read changed
        ("c", "float a = acosf(c);\n{ float c = 2.0f;\nuse(a); }", ""),  # `c` means another variable
        ("c", "static float a = acosf(c);\nuse(a);", ""),
        ("c", "float a = acosf(next_random());\nuse(a);", ""),  # would call it a second time
        ("cpp", "float a = acosf(c);\ng(a);\nuse(a);", "void g(float& r);"),
        ("cpp", "float a = acosf(c);\nunknown(a);\nuse(a);", ""),  # may bind a non-const reference
        ("cpp", "float a = acosf(c);\nfloat& r = a;\nuse(a);", ""),
        ("cpp", "float a = acosf(c);\nauto l = [&]() { a = 0; };\nuse(a);", ""),
        ("glsl", "float a = acos(c);\ng(a);\nuse(a);", "void g(inout float r) {}"),
        ("glsl", "float a = acos(c);\ng(a);\nuse(a);", "void g(out float r) { r = 1.0; }"),
        ("glsl", "float a = acos(c);\nfloat i = modf(c, a);\nuse(a);", ""),
        ("hlsl", "float a = acos(c);\nfloat s;\nsincos(c, s, a);\nuse(a);", ""),
        # A helper from an included file may take an `inout` parameter.
        ("glsl", "float a = acos(c);\nnudge(a);\nuse(a);", '#include "common.glsl"'),
        ("hlsl", "float a = acos(c);\nnudge(a);\nuse(a);", '#include "Common.hlsl"'),
    ],
)
def test_written_locals_are_not_seen_through(language: str, body: str, prelude: str) -> None:
    assert not _seen(language, body, prelude=prelude)


def test_method_receiver_counts_as_written_in_cpp() -> None:
    body = "Vec3 v = Vec3(c, c, c);\nv.normalize();\nuse(v);"
    assert not _seen("cpp", body)
    assert _seen("cpp", "Vec3 v = Vec3(c, c, c);\nfloat n = v.dot(v);\nuse(v);")


def test_unknown_cpp_call_may_write_through_a_reference() -> None:
    # `use` itself is unknown here: its argument might bind to a non-const reference.
    ctx = context("cpp", "float f(float c) {\nfloat a = acosf(c);\nuse(a);\nreturn sinf(a);\n}")
    ident = callee(calls(ctx)[-1], ctx.dialect).args[0]
    assert ctx.facts.see_through(ident) is None


def test_loops_expose_counter_start_condition_step() -> None:
    ctx = context("c", "void f(int n) { for (int i = 0; i < n; i += 2) { g(i); } while (n) { n--; } }")
    fn = ctx.root.named_children[0]
    facts = ctx.facts.facts(fn)
    loop, other = facts.loops
    assert (loop.counter, text(loop.start), text(loop.condition), text(loop.step)) == ("i", "0", "i < n", "2")
    assert other.counter is None and text(other.condition) == "(n)"
    call = next(c for c in calls(ctx) if text(c).startswith("g("))
    assert facts.enclosing_loops(call) == [loop]
    n_param = next(v for v in facts.variables if v.name == "n")
    assert facts.written_within(n_param, other.node) and not facts.written_within(n_param, loop.node)


def test_invariant_in_loop() -> None:
    ctx = context("c", "void f(float s, int n) { float t = 0; for (int i = 0; i < n; i++) { t += s * 2; g(sinf(t), sinf(s)); } }")
    facts = ctx.facts.facts(ctx.root.named_children[0])
    loop = facts.loops[0]
    args = {text(c): c for c in calls(ctx) if text(c).startswith("sinf")}
    assert facts.invariant_in(args["sinf(s)"], loop.node)
    assert not facts.invariant_in(args["sinf(t)"], loop.node)


# --- patterns and templates ---------------------------------------------------------------

@pytest.mark.parametrize(
    "code, matched",
    [
        ("sin(acos(x) * 0.5)", True),
        ("sin(0.5f * acos(x))", True),
        ("sin((acos(x)) * (0.5))", True),
        ("sin(acos(x) * 0.25)", False),
        ("sin(acos(x) + 0.5)", False),
        ("cos(acos(x) * 0.5)", False),
    ],
)
def test_pattern_commutes_and_matches_numbers_by_value(code: str, matched: bool) -> None:
    ctx = context("c", f"float f(float x) {{ return {code}; }}")
    node = calls(ctx)[0]
    assert (ctx.match("sin(0.5 * acos($x))", node) is not None) is matched


def test_repeated_metavariable_must_bind_the_same_expression() -> None:
    ctx = context("c", "void f() { g(h(a + b, a+b)); g(h(a, b)); }")
    hs = [c for c in calls(ctx) if text(c).startswith("h(")]
    assert ctx.match("h($x, $x)", hs[0]) is not None
    assert ctx.match("h($x, $x)", hs[1]) is None


def test_match_records_the_chain_of_locals() -> None:
    ctx = context("c", "float f(float c) { float t = acosf(c); float h = t / 2; return sinf(h); }")
    m = ctx.match("sin(acos($x) / 2)", calls(ctx)[-1])
    assert m is not None and [s.variable.name for s in m.through] == ["h", "t"]
    assert text(m.bindings["x"]) == "c"


@pytest.mark.parametrize(
    "code, expected",
    [
        ("r = sinf(acosf(x));", "r = sqrtf((1 - x) * (1 + x));"),
        ("r = sinf(acosf(a + b));", "r = sqrtf((1 - (a + b)) * (1 + (a + b)));"),
        ("r = sinf(acosf(a * b));", "r = sqrtf((1 - a * b) * (1 + a * b));"),
        ("r = sinf(acosf(-a));", "r = sqrtf((1 - -a) * (1 + -a));"),
        ("r = sinf(acosf(a = b));", "r = sqrtf((1 - (a = b)) * (1 + (a = b)));"),
    ],
)
def test_template_parenthesizes_by_precedence(code: str, expected: str) -> None:
    ctx = context("c", f"void f() {{ {code} }}")
    node = calls(ctx)[0]
    m = ctx.match("sin(acos($x))", node)
    assert m is not None
    out = Template("sqrt((1 - $x) * (1 + $x))").render(m, ctx.dialect)
    assert code.replace(text(node), out) == expected


@pytest.mark.parametrize(
    "context_code, expected",
    [
        ("a / tanf(acosf(x))", "a / (sqrtf((1 - x) * (1 + x)) / x)"),
        ("tanf(acosf(x)) / a", "sqrtf((1 - x) * (1 + x)) / x / a"),
        ("-tanf(acosf(x))", "-(sqrtf((1 - x) * (1 + x)) / x)"),
        ("g(tanf(acosf(x)), 1)", "g(sqrtf((1 - x) * (1 + x)) / x, 1)"),
        ("tanf(acosf(x)).y", "(sqrtf((1 - x) * (1 + x)) / x).y"),
    ],
)
def test_replacement_is_parenthesized_for_its_context(context_code: str, expected: str) -> None:
    ctx = context("c", f"void f() {{ r = {context_code}; }}")
    node = next(c for c in calls(ctx) if text(c).startswith("tanf"))
    m = ctx.match("tan(acos($x))", node)
    assert m is not None
    out = Template("sqrt((1 - $x) * (1 + $x)) / $x").render(m, ctx.dialect)
    src = ctx.src.decode()
    assert src[:node.start_byte] + out + src[node.end_byte:] == f"void f() {{ r = {expected}; }}"


def test_constants_follow_the_language() -> None:
    glsl = context("glsl", "float f(float x) { return sin(acos(x)); }")
    m = glsl.match("sin(acos($x))", calls(glsl)[0])
    assert Template("sqrt((1 - $x) * (1 + $x))").render(m, glsl.dialect) == "sqrt((1.0 - x) * (1.0 + x))"
    cpp = context("cpp", "glm::vec3 f(glm::vec3 v) { return glm::sin(glm::acos(v)); }")
    m = cpp.match("sin(acos($x))", calls(cpp)[0])
    assert Template("sqrt((1 - $x) * (1 + $x))").render(m, cpp.dialect, constants=cpp.constant_style(m)) == \
        "glm::sqrt((1.0f - v) * (1.0f + v))"


# --- fixes that delete and insert code -----------------------------------------------------

class _SinAcos(PatternRule):
    code, name, summary = "NT001", "test-sin-acos", "test rule"
    rewrites = (Rewrite("sin(acos($x))", ("sqrt((1 - $x) * (1 + $x))",), Applicability.SAFE, "test"),)

    def message(self, code: str, replacement: str) -> str:
        return f"{code} -> {replacement}"


def fixed(rule: Rule, language: str, source: str, passes: int = 5) -> str:
    src = source.encode()
    lang = LANGUAGES[language]
    for _ in range(passes):
        ctx = FileContext(lang, src, lang.parser().parse(src))
        findings = list(rule.check(ctx))
        _, edits = choose((f.fix for f in findings if f.fix), unsafe_fixes=True)
        if not edits:
            break
        src = apply_edits(src, edits)
    return src.decode()


def test_dead_declaration_is_removed_with_its_last_read() -> None:
    src = "float f(float c) {\n    float a = acosf(c);\n    return sinf(a);\n}\n"
    assert fixed(_SinAcos(), "c", src) == "float f(float c) {\n    return sqrtf((1 - c) * (1 + c));\n}\n"


def test_declaration_read_elsewhere_stays() -> None:
    src = "float f(float c) {\n    float a = acosf(c);\n    return sinf(a) + tanf(a / 2);\n}\n"
    assert fixed(_SinAcos(), "c", src) == \
        "float f(float c) {\n    float a = acosf(c);\n    return sqrtf((1 - c) * (1 + c)) + tanf(a / 2);\n}\n"


@pytest.mark.parametrize("use", ["a", "sinf((1 - u) * a)", "g(a)", "a * u"])
def test_round_trip_rules_stay_quiet_when_the_angle_is_used_as_an_angle(use: str) -> None:
    # The angle is an output or feeds more than a round trip (a slerp): no NT102 finding. A
    # plain PatternRule has no such opinion; the NT1 rules decide it in `accepts`.
    from notrig.rules.round_trips import TrigInverseCofunction

    src = f"float f(float c, float u) {{\n    float a = acosf(c);\n    return sinf(a) + {use};\n}}\n"
    assert list(TrigInverseCofunction().check(context("c", src))) == []
    assert len(list(_SinAcos().check(context("c", src)))) == 1
    quiet = "float f(float c) {\n    float a = acosf(c);\n    return sinf(a) + tanf(2 * a);\n}\n"
    assert len(list(TrigInverseCofunction().check(context("c", quiet)))) == 1  # scaled: still a round trip


def test_two_reads_rewritten_in_one_pass_free_the_declaration() -> None:
    src = "float f(float c) {\n    float a = acosf(c);\n    return sinf(a) * sinf(a);\n}\n"
    out = fixed(_SinAcos(), "c", src)
    assert "acosf" not in out and out.count("sqrtf") == 2


def test_one_declarator_of_several_is_removed() -> None:
    src = "float f(float c) {\n    float b = 2, a = acosf(c), d = 3;\n    return sinf(a) + b + d;\n}\n"
    assert "float b = 2, d = 3;" in fixed(_SinAcos(), "c", src)
    src = "float f(float c) {\n    float b = 2, a = acosf(c);\n    return sinf(a) + b;\n}\n"
    assert "float b = 2;" in fixed(_SinAcos(), "c", src)


def test_chain_of_dead_locals_goes_away() -> None:
    src = "float f(float c) {\n    float t = acosf(c);\n    float h = t;\n    return sinf(h);\n}\n"
    assert fixed(_SinAcos(), "c", src) == "float f(float c) {\n    return sqrtf((1 - c) * (1 + c));\n}\n"


def test_declaration_with_a_comment_or_side_effect_stays() -> None:
    src = "float f(float c) {\n    float a = acosf(c); // the angle\n    return sinf(a);\n}\n"
    assert fixed(_SinAcos(), "c", src) == "float f(float c) {\n    // the angle\n    return sqrtf((1 - c) * (1 + c));\n}\n"
    src = "float f(float c) {\n    float a = /* angle */ acosf(c);\n    return sinf(a);\n}\n"
    assert "float a = /* angle */ acosf(c);" in fixed(_SinAcos(), "c", src)


def test_comment_inside_rewritten_expression_makes_fix_unsafe() -> None:
    ctx = context("c", "float f(float x) { return sinf(/* why */ acosf(x)); }")
    (finding,) = _SinAcos().check(ctx)
    assert finding.fix is not None and finding.fix.applicability is Applicability.UNSAFE


class _InsertingRule(Rule):
    """Rewrites `acos(x)` into `helper_acos(x)`, adding a line before the statement and the helper."""

    code, name, summary = "NT002", "test-insert", "test rule"

    def check(self, ctx: FileContext) -> Iterator[Finding]:
        from notrig.linter.fixes import Edit, Fix

        for node in ctx.calls("acos"):
            x = callee(node, ctx.dialect).args[0]
            edits = [Edit(node.start_byte, node.end_byte, f"helper_acos({text(x)})"),
                     ctx.insert_before_statement(node, "// note")]
            helper = ctx.helper("helper_acos", "float helper_acos(float x) { return x; }", "trigfree.h")
            if helper is not None:
                edits.append(helper)
            yield ctx.finding(self, node, "test", Fix(Applicability.SAFE, "test", tuple(edits)))


def test_helper_is_included_once_after_the_includes() -> None:
    # C++ includes the header; C pastes the definition unless `reference-path` is set
    # (tests/test_edits.py).
    src = "#include <math.h>\n#include <stdio.h>\nfloat f(float x) {\n    float a = acosf(x);\n    return acosf(a);\n}\n"
    out = fixed(_InsertingRule(), "cpp", src, passes=1)
    assert out == ("#include <math.h>\n#include <stdio.h>\n#include \"trigfree.h\"\nfloat f(float x) {\n"
                   "    // note\n    float a = helper_acos(x);\n    // note\n    return helper_acos(a);\n}\n")


def test_helper_is_pasted_once_in_shaders() -> None:
    src = "#version 450\nfloat g(float x) { return acos(x); }\nvoid main() {\n    float y = acos(0.5);\n}\n"
    out = fixed(_InsertingRule(), "glsl", src, passes=1)
    assert out.count("float helper_acos(float x)") == 1
    assert out.index("float helper_acos") < out.index("float g(")
    assert "    // note\n    float y = helper_acos(0.5);" in out


def test_a_getter_that_may_write_its_receiver_is_no_pure_value() -> None:
    # `tmp.Z()` on a local vector may write `tmp` (it could be `normalize()`): a value calling it
    # is read as impure, so NT102 binds it to a fresh local instead of going quiet when the
    # same getter is called again before the use (the shape of an ECEF-to-spherical conversion).
    from notrig.linter.runner import analyze

    src = ("#include <cmath>\nstruct Vector3 { float Z() const; };\nVector3 make();\n"
           "float f(float p) {\n    Vector3 tmp = make();\n    float t = atanf(tmp.Z() / p);\n"
           "    return tmp.Z() + sinf(t);\n}\n")
    ctx = context("cpp", src)
    value = next(n for n in calls(ctx) if text(n).startswith("atanf"))
    facts = ctx.facts.facts_for(value)
    assert facts is not None and not facts.value_is_pure(value)
    lang = LANGUAGES["cpp"]
    result = analyze(src.encode(), lang, frozenset({"NT102"}), path="x.cpp")
    assert [f.code for f in result.findings] == ["NT102"]
