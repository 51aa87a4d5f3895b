"""NT3: angles compared and angles measured (NT301 angle-threshold, NT302 angle-between-acos,
NT303 atan-of-ratio), and the constant folding they share with NT203.

Constants are folded exactly: cos(T) is computed from the binary value of T to 60 digits
(decimal arithmetic, no libm), then rounded to the operand's precision toward the side that
keeps `x > C` equal to `acos(x) < T` for every x of that precision (bench/angles.py checks
it exhaustively over float32 against the C library's acosf).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from dataclasses import dataclass

from notrig.linter.constants import (
    Constant,
    constant_of,
    exact_cos,
    exact_sin,
    f32,
    literal,
    precision_of,
    rounded,
)
from notrig.linter.dataflow import FunctionFacts, Variable
from notrig.linter.fixes import Applicability
from notrig.linter.languages import Spelling
from notrig.linter.patterns import Match, Template, Unavailable, code_precedence
from notrig.linter.rule import FileContext, Finding, Rule
from notrig.linter.syntax import spelled as spell_or_name
from notrig.linter.uses import outside_parens
from notrig.linter.syntax import wrap
from notrig.linter.syntax import (
    BINARY_PRECEDENCE,
    PREC_ASSIGN,
    Callee,
    binary_operator,
    callee,
    iter_descendants,
    precedence,
    required_precedence,
    strip_parens,
    text,
)
from tree_sitter import Node


SAFE, UNSAFE, DISPLAY = Applicability.SAFE, Applicability.UNSAFE, Applicability.DISPLAY_ONLY

# --- exact constants ------------------------------------------------------------------------

# --- operands ---------------------------------------------------------------------------------

# C's fminf/fmaxf keep their own canonical names (fmin/fmax), fmin/fmax become min/max.
_CLAMPS = ("clamp($y, -1, 1)", "saturate($y)", "min(max($y, -1), 1)", "max(min($y, 1), -1)",
           "fmin(fmax($y, -1), 1)", "fmax(fmin($y, 1), -1)")
_UNIT_DOTS = ("dot(normalize($a), normalize($b))", "dot($a, $b) / (length($a) * length($b))")


def is_clamped(ctx: FileContext, x: Node) -> bool:
    return any(ctx.match(p, x) is not None for p in _CLAMPS)


def is_unit_dot(ctx: FileContext, x: Node) -> bool:
    """A cosine by construction: the dot of normalized vectors, or the dot over the lengths.
    Rounding can push it a hair past 1, where acos is NaN."""
    return any(ctx.match(p, x) is not None for p in _UNIT_DOTS)


def spelled(name: str, like: Spelling, ctx: FileContext) -> str:
    return spell_or_name(name, like, ctx.dialect)


# --- NT301 ------------------------------------------------------------------------------------

_COMPARISONS = frozenset({"<", "<=", ">", ">="})
_MIRROR = {"<": ">", ">": "<", "<=": ">=", ">=": "<="}
# acos(x) OP T  <=>  x REVERSED cos(T): acos is decreasing on [-1, 1].
_REVERSED = {"<": ">", "<=": ">=", ">": "<", ">=": "<="}
# For the reversed operator, the rounding of cos(T) that keeps the float test equal to the
# real one: x > c  <=>  x > round_down(c); x >= c  <=>  x >= round_up(c).
_ROUNDING = {">": "down", "<=": "down", "<": "up", ">=": "up"}
_PI_F32_UP = 3.1415927410125732  # float32(π), just above π: acosf(-1) returns it
_ANGLE_FORMS = ("acos($x)", "degrees(acos($x))", "abs(acos($x))", "abs(degrees(acos($x)))", "degrees(abs(acos($x)))")


_MAX_CHAIN = 8  # locals holding the angle, followed from the acos to the comparison


def comparisons(ctx: FileContext) -> Iterator[Node]:
    """The comparisons an acos can reach: its own consumer (through parentheses, degrees() and
    an angle type's accessors), or a read a definition it gives a value to reaches (a local's
    initializer or assignment, then the next local's, ...). Found from the acos calls, so a
    file with thousands of other comparisons costs nothing."""
    found: dict[int, Node] = {}
    starts: list[tuple[Node, int]] = [(call, 0) for call in ctx.calls("acos")]
    # A project function whose meaning is an acos of something the vocabulary cannot say
    # (`vcg::AngleN(a, b)`: acos of `a * b`, the class's dot).
    starts += [(call, 0) for call in ctx.calls(None)
               if (info := ctx.callee(call)).entry is not None and info.entry.head == "acos" and info.name is None]
    facts: FunctionFacts | None  # also the facts at each consumer below, where there may be none
    var: Variable | None
    for function in ctx.facts.functions_holding(b"acos", b"ACos", b"Acos"):
        facts = ctx.facts.facts(function)
        for var in facts.direct_initializations:
            if _mentions_acos(ctx, var.value):  # type: ignore[arg-type]
                starts += [(read, 1) for read in facts.reached_reads(var.declarator, var)]
    for start in starts:
        pending = [start]
        while pending:
            node, depth = pending.pop()
            node, parent = outside_parens(node)
            while parent is not None:
                carrier = _carrier(ctx, node, parent)
                if carrier is None:
                    break
                node, parent = outside_parens(carrier)
            if parent is not None and parent.type == "binary_expression" and binary_operator(parent) == "-" and \
                    (other := _other_operand(parent, node)) is not None and \
                    (half := constant_of(ctx, other)) is not None and abs(half.value - math.pi / 2) < 1e-6:
                up, above = outside_parens(parent)  # `abs(a - pi/2)`: NT301's distance from a right angle
                if above is not None and above.type == "argument_list" and above.parent is not None and \
                        ctx.callee(above.parent).name == "abs":
                    node, parent = outside_parens(above.parent)
            if parent is not None and parent.type in ("argument_list", "initializer_list") and \
                    parent.parent is not None and parent.parent.type == "init_declarator" and \
                    len([c for c in parent.named_children if c.type != "comment"]) == 1:
                node, parent = parent, parent.parent  # `Radian a(acos(d))`, `float a{acos(d)}`
            if parent is None:
                continue
            if parent.type == "binary_expression" and binary_operator(parent) in _COMPARISONS:
                found[parent.id] = parent
            elif parent.type == "init_declarator" and depth < _MAX_CHAIN:
                var = declared_variable(ctx, parent.child_by_field_name("declarator"))
                facts = ctx.facts.facts_for(parent)
                if var is not None and facts is not None:
                    pending += [(read, depth + 1) for read in facts.reached_reads(parent, var)]
            elif parent.type == "assignment_expression" and depth < _MAX_CHAIN and \
                    (right := parent.child_by_field_name("right")) is not None and \
                    right.id == node.id:
                left = parent.child_by_field_name("left")
                facts = ctx.facts.facts_for(parent)
                var = facts.resolve(left) if facts is not None and left is not None and left.type == "identifier" else None
                if var is not None and facts is not None:
                    pending += [(read, depth + 1) for read in facts.reached_reads(parent, var)]
    yield from sorted(found.values(), key=lambda n: n.start_byte)


def _other_operand(binary: Node, node: Node) -> Node | None:
    left, right = binary.child_by_field_name("left"), binary.child_by_field_name("right")
    if left is None or right is None:
        return None
    return right if left.id == node.id else left if right.id == node.id else None


def _carrier(ctx: FileContext, node: Node, parent: Node) -> Node | None:
    """The call that hands `node`'s angle on unchanged or in other units: `degrees(a)`, an angle
    type's accessor `a.valueRadians()` (linter/knowledge), `Radian(a)`."""
    if parent.type == "argument_list" and parent.parent is not None and parent.parent.type == "call_expression":
        call = parent.parent
        info = ctx.matcher.callee(call)
        # abs() of an acos is the acos itself: it is never negative.
        if info.name in ("degrees", "abs") or (info.entry is not None and info.entry.expands in ("$0", "degrees($0)", "radians($0)")
                                      and info.args and info.args[0].id == node.id):
            return call
        return None
    if parent.type == "field_expression" and parent.parent is not None and parent.parent.type == "call_expression":
        call = parent.parent
        info = ctx.matcher.callee(call)
        if info.entry is not None and info.entry.expands in ("$0", "degrees($0)") and info.args and \
                info.args[0].id == node.id:
            return call
    return None


@dataclass
class Threshold:
    """`acos(x) OP T` with the acos normalized to the left."""

    node: Node  # the comparison
    match: Match  # the acos side
    op: str
    limit: Node  # T as written
    in_degrees: bool


def _threshold(ctx: FileContext, node: Node) -> Threshold | None:
    left, right = node.child_by_field_name("left"), node.child_by_field_name("right")
    if left is None or right is None:
        return None
    for side, other, op in ((left, right, binary_operator(node)), (right, left, _MIRROR[binary_operator(node)])):
        for form in _ANGLE_FORMS:
            m = ctx.match(form, side)
            if m is not None and ctx.match("acos($z)", other) is None and not _mentions_acos(ctx, other):
                return Threshold(node, m, op, other, "degrees" in form)
    return None


def _mentions_acos(ctx: FileContext, node: Node) -> bool:
    node = ctx.matcher.resolved(node)
    return any(sub.type == "call_expression" and ctx.matcher.callee(sub).name == "acos" for sub in iter_descendants(node))


def angle_compared_only(ctx: FileContext, m: Match, within: Node | None = None) -> bool:
    """Whether every read of each local the match went through is a side of a comparison
    (each of which is then its own finding; `within`: or inside that one), printed, or under
    a sine or cosine NT1 rewrites: otherwise the angle is needed as an angle."""
    chain = [(s.value.start_byte, s.value.end_byte) for s in m.through]
    if within is not None:
        chain.append((within.start_byte, within.end_byte))
    for seen in m.through:
        for read in seen.reads:
            if any(a <= read.start_byte < b for a, b in chain):
                continue
            node, parent = outside_parens(read)
            while parent is not None:
                carrier = _carrier(ctx, node, parent)
                if carrier is None:
                    break
                node, parent = outside_parens(carrier)
            if parent is not None and parent.type == "call_expression":
                continue
            if parent is not None and parent.type == "binary_expression" and binary_operator(parent) in _COMPARISONS:
                continue
            if printed(read) or _under_forward_trig(ctx, read):
                continue
            return False
    return True


def printed(read: Node) -> bool:
    """Whether `read` is an argument of a call that also takes a string literal: a log line or a
    formatted message (`RCLCPP_INFO(logger, "angle %lf", a)`), which shows the angle and needs it
    for nothing else."""
    node, parent = outside_parens(read)
    if parent is None or parent.type != "argument_list" or parent.parent is None or \
            parent.parent.type != "call_expression":
        return False
    return any(arg.type in ("string_literal", "concatenated_string", "raw_string_literal")
               for arg in parent.named_children)


def _under_forward_trig(ctx: FileContext, read: Node) -> bool:
    """Whether `read`, scaled or offset by constants, is the argument of sin/cos/tan: `cos(a / 2)`,
    the multiple-angle forms NT1 rewrites without the angle."""
    _, parent = _climb(ctx, read)
    return parent is not None and parent.type == "argument_list" and parent.parent is not None and \
        ctx.callee(parent.parent).name in _FORWARD


class AngleThreshold(Rule):
    """## What it does
    Finds an angle from `acos` compared with a threshold: `acos(d) < T` with any comparison,
    the acos on either side, `degrees(acos(d)) > 30.0`, `acos(d) < radians(30.0)`, also
    through a local (`float a = acos(d); if (a < 0.1) ...`).

    ## Why is this bad?
    acos is decreasing on [-1, 1], so `acos(d) < T` is `d > cos(T)`: the cosine of a constant
    folds at compile time and the test becomes one comparison (about 14× faster at g++ -O2,
    bench/angles.py). The acos form is also wrong at the edge: the dot of two normalized
    float vectors that are nearly parallel rounds above 1 often (15.5% of such pairs in the
    catalog's measure), acos is NaN there, and the test silently says "not within T".

    ## Example
    ```glsl
    if (acos(dot(normalize(a), normalize(b))) < radians(5.0)) { ... }
    ```

    ## Use instead
    ```glsl
    if (dot(normalize(a), normalize(b)) > 0.99619472) { ... }
    ```
    The constant is cos(T) computed from T's exact value (60 digits) and rounded, in the
    operand's precision, toward the side that keeps `d > C` equal to the exact `acos(d) < T`
    for every d: down for `>` and `<=`, up for `<` and `>=`. bench/angles.py checks it over
    every float32 in [-1, 1] for 11 thresholds from 0.5° to 179°: the rewrite agrees with the
    exact test everywhere. glibc's acosf test itself differs from the exact one at 0–3 floats per
    T (its result rounds onto T), so the rewrite differs from the original there, by being
    right; at T = float(π/2), just above π/2, acosf(d) rounds to T for every |d| < 4.4e-8, so
    the original says false for all those tiny d where acos(d) < T holds. With `degrees()`
    the original also rounds acos(d)·180/π, which can move its boundary by a float or so.

    ## Fix safety
    Safe when T is a constant in [0, π] and the operand is clamped to [-1, 1] or is a dot of
    normalized vectors (or a dot over the product of the lengths): then the two tests differ
    only where the original was NaN, an improvement. Unsafe otherwise: for |d| > 1 the original
    says false and the rewrite may say true; with a threshold that is not constant the rewrite
    `d > cos(T)` also differs for T outside [0, π]. A constant T outside [0, π] makes the
    comparison constant: reported, with a display-only note. Long double code is unsafe: the
    constant is folded to double only.
    """

    code = "NT301"
    name = "angle-threshold"
    summary = "`acos(d) < T` → `d > cos(T)` (comparison reversed, constant folded toward the safe side)"
    needs = (b"acos",)

    def check(self, ctx: FileContext) -> Iterator[Finding]:
        for node in comparisons(ctx):
            found = _threshold(ctx, node)
            if found is None:
                finding = self._two_angles(ctx, node) or self._right_angle(ctx, node)
                if finding is not None:
                    yield finding
                continue
            if found.match.through and not angle_compared_only(ctx, found.match):
                continue
            finding = self._finding(ctx, found)
            if finding is not None:
                yield finding

    def _two_angles(self, ctx: FileContext, node: Node) -> Finding | None:
        """`acos(x) > acos(y)` is `x < y`: acos is decreasing on [-1, 1]."""
        left, right = node.child_by_field_name("left"), node.child_by_field_name("right")
        if left is None or right is None:
            return None
        sides: list[tuple[Match, bool]] = []
        for side in (left, right):
            for form in ("acos($x)", "abs(acos($x))", "degrees(acos($x))"):
                m = ctx.match(form, side)
                if m is not None:
                    sides.append((m, "degrees" in form))
                    break
            else:
                return None
        (ml, deg_l), (mr, deg_r) = sides
        if deg_l != deg_r or (ml.through and not angle_compared_only(ctx, ml, node)) or \
                (mr.through and not angle_compared_only(ctx, mr, node)):
            return None
        op = _REVERSED[binary_operator(node)]
        xl, xr = ml.bindings["x"], mr.bindings["x"]
        need = BINARY_PRECEDENCE[op] + 1
        content = f"{wrap(text(xl), precedence(xl), need)} {op} {wrap(text(xr), precedence(xr), need)}"
        whole = Match(node, {**{f"l{k}": v for k, v in ml.bindings.items()}, **{f"r{k}": v for k, v in mr.bindings.items()}},
                      [*ml.through, *mr.through], [*ml.calls, *mr.calls])
        return self._comparison_rewrite(
            ctx, whole, content, op,
            "acos rounds: for arguments a few ulps apart it can return the same value, where the "
            "comparison of the arguments decides; for |x| > 1 acos is NaN and the original says false",
            "Angle comparison: `{code}` takes two acos only to compare the angles; acos is decreasing, so "
            "compare the cosines instead: `{content}`")

    def _right_angle(self, ctx: FileContext, node: Node) -> Finding | None:
        """`abs(acos(x) - pi/2) > T` is `abs(x) > sin(T)`: acos(x) - π/2 = -asin(x), and |asin|
        grows with |x| (for T in [0, π/2])."""
        left, right = node.child_by_field_name("left"), node.child_by_field_name("right")
        if left is None or right is None:
            return None
        for side, limit, op in ((left, right, binary_operator(node)), (right, left, _MIRROR[binary_operator(node)])):
            for form in ("abs(acos($x) - $h)", "abs($h - acos($x))"):
                m = ctx.match(form, side)
                if m is None or _mentions_acos(ctx, limit):
                    continue
                half = constant_of(ctx, m.bindings["h"])
                if half is None or abs(half.value - math.pi / 2) > 1e-6:
                    continue
                if m.through and not angle_compared_only(ctx, m, node):
                    return None
                return self._right_angle_finding(ctx, node, m, op, limit)
        return None

    def _right_angle_finding(self, ctx: FileContext, node: Node, m: Match, op: str, limit: Node) -> Finding | None:
        x = m.bindings["x"]
        acos_call = next((n for n, info in m.calls if info.name == "acos"), m.node)
        spelling = ctx.matcher.callee(acos_call).spelling
        abs_call = next((n for n, info in m.calls if info.name == "abs"), None)
        absolute = ctx.callee(abs_call).raw if abs_call is not None else spelled("abs", spelling, ctx)
        constant = constant_of(ctx, limit)
        precision = precision_of(ctx, spelling, x)
        if constant is not None:
            if not 0.0 <= constant.value <= math.pi / 2:
                return None
            folded_in = "double" if precision == "long double" else precision
            bound = literal(rounded(exact_sin(constant.value), folded_in, _ROUNDING[op]), folded_in, ctx)
        else:
            bound = f"{spelled('sin', spelling, ctx)}({text(limit)})"
        content = f"{absolute}({text(x)}) {op} {bound}"
        return self._comparison_rewrite(
            ctx, Match(node, dict(m.bindings), list(m.through), list(m.calls)), content, op,
            "the original subtracts a rounded π/2 from a rounded acos, so near the threshold the two "
            "tests may split floats differently; for a threshold outside [0, π/2] they differ",
            "Angle threshold: `{code}` measures how far an acos angle is from a right angle, which is "
            "|asin(x)|: compare the absolute cosine with the sine of the tolerance instead: `{content}`")

    def _comparison_rewrite(self, ctx: FileContext, whole: Match, content: str, op: str, reason: str,
                            message: str) -> Finding | None:
        """The unsafe replacement of the comparison `whole.node` by `content` (a comparison by
        `op`, parenthesized where its context binds tighter), with `message` filled in with the
        original's code and the content."""
        node = whole.node
        if BINARY_PRECEDENCE[op] < required_precedence(node):
            content = f"({content})"
        fix = ctx.replacement(whole, content, UNSAFE, f"Replace with `{content}`", reason)
        return ctx.finding(self, node, message.format(code=" ".join(text(node).split()), content=content), fix)

    def _finding(self, ctx: FileContext, t: Threshold) -> Finding | None:
        m = t.match
        acos_call = next((n for n, info in m.calls if info.name == "acos" or
                          (info.entry is not None and info.entry.head == "acos")), m.node)
        spelling = ctx.matcher.callee(acos_call).spelling
        constant = constant_of(ctx, t.limit)
        op = _REVERSED[t.op]
        if "x" in m.bindings:
            x = m.bindings["x"]
            x_code = wrap(text(x), precedence(x), BINARY_PRECEDENCE[op] + 1)
        else:
            # Part of a project function's meaning (`vcg::AngleN(a, b)` is acos of `a*b`, clamped):
            # written at the call site in its own code.
            try:
                x_code = Template("$x").render(m, ctx.dialect, spelling, bare=True)
            except Unavailable:
                return None
            x_code = wrap(x_code, code_precedence(x_code), BINARY_PRECEDENCE[op] + 1)
            x = acos_call
        precision = precision_of(ctx, spelling, x)
        code = " ".join(text(t.node).split())
        if constant is not None:
            angle = constant.value * math.pi / 180 if t.in_degrees else constant.value
            if t.in_degrees and constant.float32:
                angle = f32(angle)
            if not 0.0 <= angle <= _PI_F32_UP:
                always = (t.op in ("<", "<=")) == (angle > 0)
                message = (f"Angle threshold outside [0, π]: acos lies in [0, π], so `{code}` is always "
                           f"{'true' if always else 'false'} (NaN aside)")
                fix = ctx.display_only(f"Replace with `{'true' if always else 'false'}`",
                                       "a constant comparison is most likely a unit mix-up (degrees for radians): the intent cannot be known")
                return ctx.finding(self, t.node, message, fix)
            folded_in = "double" if precision == "long double" else precision
            value = rounded(exact_cos(angle), folded_in, _ROUNDING[op])
            bound = literal(value, folded_in, ctx)
        else:
            limit = text(t.limit)
            if t.in_degrees:
                limit = f"{spelled('radians', spelling, ctx)}({limit})"
            bound = f"{spelled('cos', spelling, ctx)}({limit})"
        content = f"{x_code} {op} {bound}"
        if BINARY_PRECEDENCE[op] < required_precedence(t.node):
            content = f"({content})"
        level, reason = self._level(ctx, x, constant, precision, bool(m.unclamped))
        if m.approximate and level is SAFE:
            level, reason = UNSAFE, (f"`{m.approximate[0]}` returns something else for some inputs (a guard the "
                                     "rewrite does not keep)")
        whole = Match(t.node, dict(m.bindings), list(m.through), list(m.calls))
        fix = ctx.replacement(whole, content, level, f"Replace with `{content}`", reason)
        folded = " (cos(T) folded, rounded toward the safe side)" if constant is not None else ""
        message = (f"Angle threshold: `{code}` takes acos only to compare the angle; compare the cosine"
                   f" instead{folded}: `{content}`")
        return ctx.finding(self, t.node, message, fix)

    def _level(self, ctx: FileContext, x: Node, constant: Constant | None, precision: str,
               clamped: bool = False) -> tuple[Applicability, str]:
        if constant is None:
            return UNSAFE, ("the threshold is not a constant: for T outside [0, π] `d > cos(T)` differs from `acos(d) < T`, "
                            "and for T below 2.4e-4 (float32) cos(T) rounds to 1, so d = 1 no longer passes")
        if precision == "long double":
            return UNSAFE, "cos(T) is folded to double, not to long double: long doubles within 1e-16 of cos(T) may be tested differently"
        if clamped or is_clamped(ctx, x) or is_unit_dot(ctx, x):
            return SAFE, ("acos is decreasing, and cos(T) is rounded so that both tests agree on every value in "
                          "[-1, 1]; where the dot rounded past ±1 the original was NaN (always false)")
        return UNSAFE, "for |d| > 1 acos(d) is NaN and the original says false; the rewrite may say true"


# --- NT302 ------------------------------------------------------------------------------------

_BETWEEN = (
    ("acos(dot($a, $b) / (length($a) * length($b)))", "ratio"),
    ("acos(dot(normalize($a), normalize($b)))", "normalized"),
    ("acos(clamp(dot($a, $b) / (length($a) * length($b)), -1, 1))", "ratio"),
    ("acos(clamp(dot(normalize($a), normalize($b)), -1, 1))", "normalized"),
    ("acos(min(max(dot($a, $b) / (length($a) * length($b)), -1), 1))", "ratio"),
    ("acos(min(max(dot(normalize($a), normalize($b)), -1), 1))", "normalized"),
    ("acos(max(min(dot($a, $b) / (length($a) * length($b)), 1), -1))", "ratio"),
    ("acos(max(min(dot(normalize($a), normalize($b)), 1), -1))", "normalized"),
    # The dot of vectors unit by construction (normalized in place, axes, unit parameters): the
    # angle only if they are unit, which the rewrite does not need.
    ("acos(dot($a, $b))", "unit"),
    ("acos(clamp(dot($a, $b), -1, 1))", "unit"),
    ("acos(min(max(dot($a, $b), -1), 1))", "unit"),
    ("acos(max(min(dot($a, $b), 1), -1))", "unit"),
)
_UNIT = ("acos of the dot is the angle only for unit vectors, which the code assumes here; the rewrite gives the "
         "angle for any lengths, so the results differ wherever the vectors are not unit")
# A type name ending in Vec2/Vector3 (with a scalar letter) names a vector of that size:
# `Vector3`, `Eigen::Vector3f`, `btVector3`, `LVector3d`, `osg::Vec3d`, `RowVector3S`.
_VEC2 = re.compile(r"(?:\b(?:[bdiu]?vec2|float2|double2|half2|min16float2|glm::[a-z]*vec2)|Vec(?:tor)?2[fdS]?)\b")
_VEC3 = re.compile(r"(?:\b(?:[bdiu]?vec3|float3|double3|half3|min16float3|glm::[a-z]*vec3)|Vec(?:tor)?3[fdS]?)\b")
# A method dot's family spells the cross product and the length its own way (Eigen otherwise).
_METHOD_SPELLINGS = {"dotProduct": ("dotProduct", "crossProduct", "length"),
                     "DotProduct": ("DotProduct", "CrossProduct", "Length")}
_METHOD_FAMILY = {"dot": "eigen", "dotProduct": "ogre", "DotProduct": "urho3d"}
_SWIZZLE = re.compile(r"^(?:[xyzw]{2,4}|[rgba]{2,4})$")
_BUILDER_NAME = re.compile(r"(?i)angle|axis|rotat|slerp")
_FORWARD = frozenset({"sin", "cos", "tan"})
_RANGE = ("the cross product squares |a||b|: in float32 it overflows for |a||b| > 1.8e19 and "
          "loses precision below 1e-19 (float64: outside 1e-154..1e154), where the original is finite")
_GLM_ANGLE = ("glm::angle assumes unit vectors (it is acos of the clamped dot): the rewrite gives the true angle "
              "for any lengths, so the result changes wherever the arguments are not normalized")
_ZERO_CLAMP = ("at a zero vector the clamp turns the NaN of 0/0 into ±1 on some implementations (llvmpipe: the "
               "original gives π) where the rewrite gives atan2(0, 0)")
_IF_CLAMP = ("the local the if-statements clamp stays with them, and the rewrite no longer reads it: "
             "remove them by hand")
_ZERO_METHOD = ("Eigen's normalized() returns a zero vector unchanged, so at a zero vector the original is "
                "acos(0) = π/2 where the rewrite is atan2(0, 0) = 0")
_RANGE_NORMALIZED = ("the rewrite works on the normalized vectors the original already computes, so its "
                     "magnitudes stay near 1 and it is at least as accurate everywhere (measured)")


def _vector_kind(ctx: FileContext, node: Node) -> int:
    """2 or 3 when the declared type of the vector says so (seen through normalize() and a
    sign), or its constructor (`float2(0, 1)`), or a swizzle of a shading language (`v.xz`)."""
    node = strip_parens(node)
    for _ in range(8):
        if node.type == "unary_expression" and binary_operator(node) in ("-", "+") and \
                (argument := node.child_by_field_name("argument")) is not None:
            node = strip_parens(argument)
            continue
        if node.type == "call_expression" and ctx.matcher.callee(node).name == "normalize" and \
                ctx.matcher.callee(node).args:
            node = strip_parens(ctx.matcher.callee(node).args[0])
            continue
        break
    if node.type == "call_expression":
        info = ctx.matcher.callee(node)
        raw = "".join(info.raw.split())
        if info.constructor or info.name is None:
            return 2 if _VEC2.fullmatch(raw) else 3 if _VEC3.fullmatch(raw) else 0
        return 0
    if node.type == "field_expression" and not ctx.dialect.c_suffixes and \
            (field := node.child_by_field_name("field")) is not None and _SWIZZLE.match(text(field)):
        return len(text(field)) if len(text(field)) in (2, 3) else 0
    if node.type != "identifier":
        return 0
    var = ctx.facts.variable_of(node)
    if var is None:
        return 0
    if _VEC2.search(var.type_text):
        return 2
    if _VEC3.search(var.type_text):
        return 3
    return known_vector_size(ctx, var.type_text)


def _declared_type(ctx: FileContext, node: Node) -> str:
    """The declared type of the operand (seen through normalize() and a sign), "" if unknown."""
    node = strip_parens(node)
    for _ in range(8):
        if node.type == "unary_expression" and (argument := node.child_by_field_name("argument")) is not None:
            node = strip_parens(argument)
        elif node.type == "call_expression" and ctx.matcher.callee(node).name == "normalize" and \
                ctx.matcher.callee(node).args:
            node = strip_parens(ctx.matcher.callee(node).args[0])
        else:
            break
    var = ctx.facts.variable_of(node) if node.type == "identifier" else None
    return var.type_text if var is not None else ""


def _quaternion(ctx: FileContext, node: Node) -> bool:
    """Whether the operand is declared a quaternion (`Eigen::Quaterniond`, `glm::quat`): the
    acos of a dot of rotations is a rotation's angle, which labelled code keeps (libigl)."""
    type_text = _declared_type(ctx, node)
    if re.search(r"(?i)quat", type_text):
        return True
    from notrig.linter.knowledge import for_language

    plain = re.sub(r"\b(?:const|volatile|struct|class)\b|[&*]", "", type_text).strip()
    known = for_language(ctx.dialect.name).types.get(plain) or for_language(ctx.dialect.name).types.get(
        plain.split("::")[-1])
    return known is not None and known.kind == "quaternion"


def _operand_family(ctx: FileContext, node: Node) -> str:
    """The library whose type the operand is declared with ("eigen" for `Eigen::Vector3f`), or ""."""
    node = strip_parens(node)
    while node.type == "call_expression" and ctx.matcher.callee(node).name == "normalize" and ctx.matcher.callee(node).args:
        node = strip_parens(ctx.matcher.callee(node).args[0])
    var = ctx.facts.variable_of(node) if node.type == "identifier" else None
    if var is None:
        return ""
    if "Eigen::" in var.type_text:
        return "eigen"
    from notrig.linter.knowledge import for_language

    plain = re.sub(r"\b(?:const|volatile|struct|class)\b|[&*]", "", var.type_text).strip()
    known = for_language(ctx.dialect.name).types.get(plain) or for_language(ctx.dialect.name).types.get(
        plain.split("::")[-1])
    return known.family if known is not None else ""


def known_vector_size(ctx: FileContext, type_text: str) -> int:
    """The size of a vector type the knowledge table declares (`btVector3`, `Ogre::Vector3`), 0 else."""
    from notrig.linter.knowledge import for_language

    plain = re.sub(r"\b(?:const|volatile|struct|class)\b|[&*]", "", type_text).strip()
    known = for_language(ctx.dialect.name).types.get(plain) or for_language(ctx.dialect.name).types.get(
        plain.split("::")[-1])
    if known is None or known.kind != "vector":
        return 0
    size = known.data.get("size")
    return size if isinstance(size, int) and size in (2, 3) else 0


def declared_variable(ctx: FileContext, ident: Node | None) -> Variable | None:
    """The variable a declarator's own identifier declares (resolve() skips it on purpose)."""
    if ident is None or ident.type != "identifier":
        return None
    facts = ctx.facts.facts_for(ident)
    if facts is None:
        return None
    return next((v for v in facts.variables if v.node.id == ident.id), None)


def _consumer(node: Node) -> Node | None:
    _, parent = outside_parens(node)
    return parent


def _climb(ctx: FileContext, node: Node) -> tuple[Node, Node | None]:
    """`node` widened over what keeps its angle (constant factors and offsets, negation,
    degrees(), an angle type's accessors), and what consumes it then."""
    node, parent = outside_parens(node)
    while parent is not None:
        if parent.type == "unary_expression" and binary_operator(parent) in ("-", "+"):
            node, parent = outside_parens(parent)
            continue
        if parent.type == "binary_expression" and binary_operator(parent) in ("*", "/", "+", "-"):
            left, right = parent.child_by_field_name("left"), parent.child_by_field_name("right")
            other = right if left is not None and left.id == node.id else left
            if other is not None and constant_of(ctx, other) is not None:
                node, parent = outside_parens(parent)
                continue
        carrier = _carrier(ctx, node, parent)
        if carrier is None:
            break
        node, parent = outside_parens(carrier)
    return node, parent


def _angle_reads(ctx: FileContext, node: Node) -> list[Node]:
    """Where the angle `node` computes goes: the reads of the local it initializes, or itself."""
    top, parent = _climb(ctx, node)
    if parent is not None and parent.type == "init_declarator":
        var = declared_variable(ctx, parent.child_by_field_name("declarator"))
        facts = ctx.facts.facts_for(parent)
        if var is not None and facts is not None:
            return facts.reached_reads(parent, var)
    return [node]


def _angle_goes_elsewhere(ctx: FileContext, node: Node, depth: int = 0) -> bool:
    """The angle feeds another rule's smell: a comparison (NT301), sin/cos/tan of it (NT1),
    an axis-angle builder or slerp (NT201/NT202), directly or through a local (also one it is
    assigned to again, folded: `a = pi - a`)."""
    targets = _angle_reads(ctx, node)
    if not targets:
        return False
    for target in targets:
        # Scaled, negated or offset by constants (degrees), or converted: still the angle.
        node, parent = _climb(ctx, target)
        if parent is None:
            return False
        if parent.type == "binary_expression" and binary_operator(parent) in _COMPARISONS:
            continue
        if parent.type == "assignment_expression" and depth < 3 and binary_operator(parent) == "=" and \
                (right := parent.child_by_field_name("right")) is not None and right.id == node.id and \
                (left := parent.child_by_field_name("left")) is not None and left.type == "identifier" and \
                (facts := ctx.facts.facts_for(parent)) is not None and (var := facts.resolve(left)) is not None:
            reads = facts.reached_reads(parent, var)
            if reads and all(_angle_goes_elsewhere(ctx, read, depth + 1) for read in reads):
                continue
            return False
        if printed(target) and _compared_beside(ctx, targets):
            continue  # shown in a message beside the comparison (NT301 reports it so too)
        if _constructed_builder(ctx, node, parent):
            continue  # `Eigen::AngleAxisf r(angle, axis);`: the builder constructed in a declaration
        if parent.type == "argument_list" and parent.parent is not None:
            info = ctx.callee(parent.parent)
            if info.name in _FORWARD or (info.name is None and _BUILDER_NAME.search(info.raw)):
                continue
            if info.name is None and any(_holds_cross(ctx, arg) for arg in info.args):
                continue  # beside a cross product: an axis-angle builder of the project (NT201's)
        return False
    return True


def _constructed_builder(ctx: FileContext, node: Node, parent: Node) -> bool:
    """Whether `parent` holds the arguments of a declaration constructing an axis-angle type:
    `Eigen::AngleAxisf r(angle, axis);`, `T r{angle, axis};` (also where the grammar read the
    first as a function's declaration and the dataflow read its arguments apart)."""
    if node.type == "identifier" and (original := ctx.tree.root_node.descendant_for_byte_range(
            node.start_byte, node.end_byte)) is not None and original.id != node.id:
        around: Node | None = original.parent
        for _ in range(6):
            if around is None:
                return False
            if around.type == "declaration":
                declared = around.child_by_field_name("type")
                return declared is not None and _BUILDER_NAME.search(text(declared)) is not None
            around = around.parent
        return False
    up: Node | None = parent
    for _ in range(3):
        if up is None or up.type not in ("argument_list", "initializer_list", "comma_expression",
                                         "parenthesized_expression"):
            return False
        up = up.parent
        if up is not None and up.type == "init_declarator":
            declaration = up.parent
            declared = declaration.child_by_field_name("type") if declaration is not None else None
            return declared is not None and _BUILDER_NAME.search(text(declared)) is not None
    return False


def _compared_beside(ctx: FileContext, targets: list[Node]) -> bool:
    """Whether the targets that are not printed exist and each is a side of a comparison."""
    others = [t for t in targets if not printed(t)]
    for target in others:
        _, parent = _climb(ctx, target)
        if parent is None or parent.type != "binary_expression" or binary_operator(parent) not in _COMPARISONS:
            return False
    return bool(others)


def _kinds_agree(ctx: FileContext, m: Match) -> bool:
    """Whether the sizes the operands' types say (where they say one) are the same."""
    return len({_vector_kind(ctx, m.bindings["a"]), _vector_kind(ctx, m.bindings["b"])} - {0}) <= 1


def _only_under_trig(ctx: FileContext, node: Node) -> bool:
    """Whether every read of the angle `node` computes (or `node` itself) stands somewhere inside
    the argument of a sin/cos/tan call: `sin((1 - t) * theta)`."""
    return _reads_under_trig(ctx, _angle_reads(ctx, node), 3)


def _reads_under_trig(ctx: FileContext, targets: list[Node], depth: int) -> bool:
    """Each target inside a sin/cos/tan argument, or inside the initializer of a local whose
    reads all are (`const float s = acosf(d) * t; … cosf(s) … sinf(s)`, LumixEngine's slerp)."""
    if not targets:
        return False
    for target in targets:
        up = target.parent
        found = False
        for _ in range(12):
            if up is not None and up.type == "init_declarator" and depth > 0:
                var = declared_variable(ctx, up.child_by_field_name("declarator"))
                facts = ctx.facts.facts_for(up)
                found = var is not None and facts is not None and \
                    _reads_under_trig(ctx, facts.reached_reads(up, var), depth - 1)
                break
            if up is None or up.type in ("expression_statement", "return_statement", "init_declarator",
                                         "compound_statement", "declaration"):
                break
            if up.type == "argument_list" and up.parent is not None and ctx.callee(up.parent).name in _FORWARD:
                found = True
                break
            up = up.parent
        if not found:
            return False
    return True


def _holds_cross(ctx: FileContext, node: Node) -> bool:
    resolved = ctx.matcher.resolved(node)
    for sub in iter_descendants(resolved):
        if sub.type == "call_expression" and ctx.callee(sub).name == "cross":
            return True
    return False


class AngleBetweenAcos(Rule):
    """## What it does
    Finds the angle between two vectors computed with acos:
    `acos(dot(a, b) / (length(a) * length(b)))`, `acos(dot(normalize(a), normalize(b)))`,
    clamped or not, Eigen's `acos(a.dot(b) / (a.norm() * b.norm()))`, where the angle is used
    as an angle (returned, stored, printed).

    ## Why is this bad?
    acos is ill-conditioned at ±1: near 0 and π its derivative is infinite, so the rounding of
    the dot alone costs about sqrt(2·eps) of angle — 6.9e-4 rad in float32 (catalog; measured
    by bench/angles.py) for vectors that are nearly parallel, and NaN when the dot rounds past
    1 (hence the clamps). `atan2(|a×b|, a·b)` is accurate at every angle (5e-8 rad near 0 in
    float32), needs no normalize and no clamp. It is an accuracy rule: it runs at 0.73× the
    speed of the acos form in float32 and 1.0× in float64 (g++ -O2; the catalog says 0.76×).

    ## Example
    ```cpp
    float angle = std::acos(glm::dot(a, b) / (glm::length(a) * glm::length(b)));
    ```

    ## Use instead
    ```cpp
    float angle = std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
    ```
    GLSL spells it `atan(length(cross(a, b)), dot(a, b))`; Eigen `std::atan2(a.cross(b).norm(),
    a.dot(b))`. For 2D vectors the cross product is the perp-dot, and the unsigned angle is
    `atan2(abs(a.x * b.y - a.y * b.x), dot(a, b))`. A comparison of the angle with a threshold
    is NT301's, sin/cos of it NT1's, an axis-angle builder fed it NT201's.

    ## Fix safety
    Safe for `acos(dot(normalize(a), normalize(b)))` on 3-vectors: the rewrite keeps the
    normalized vectors, so nothing can over- or underflow that did not before, and it is at
    least as accurate at every angle, max and mean (bench/angles.py: float32 near 0, 6.9e-4 vs
    5.3e-8 rad; uniform mean 3.4e-7 vs 4.4e-8). Unsafe for the ratio form on raw vectors: the
    cross product squares |a||b|, which overflows in float32 for |a||b| > 1.8e19 (error 1.6 rad
    measured at 1e10..1e18) and loses precision below 1e-19, where the original is finite.
    Unsafe for the clamped forms: at a zero vector a clamp may turn the NaN of 0/0 into ±1
    (llvmpipe does; the original then says π), where the rewrite gives atan2(0, 0). Unsafe
    for Eigen's `normalized()`, which returns a zero vector unchanged (acos(0) = π/2 against
    atan2(0, 0) = 0). Unsafe in 2D, where the perp-dot reads `.x` and `.y`. Display-only where
    the operands' dimension is unknown (a C struct with its own dot): the cross product would
    need a function the file may not have. `glm::angle(a, b)` on 3-vectors is itself
    `acos(clamp(dot(a, b), -1, 1))` (glm/gtx/vector_angle.inl) and is reported too, unsafe:
    glm requires unit arguments and the rewrite gives the true angle for any lengths.
    """

    code = "NT302"
    name = "angle-between-acos"
    summary = "`acos(dot(a,b)/(|a||b|))` → `atan2(length(cross(a,b)), dot(a,b))` (accurate near 0 and π)"
    needs = (b"acos",)

    def check(self, ctx: FileContext) -> Iterator[Finding]:
        if b"angle" in ctx.src:  # glm::angle: the other calls need not be looked at
            for node in ctx.calls(None):
                finding = self._glm_angle(ctx, node)
                if finding is not None:
                    yield finding
        for node in ctx.calls("acos"):
            for pattern, form in _BETWEEN:
                m = ctx.match(pattern, node)
                if m is None:
                    continue
                # Inside a rotation NT201/NT202 report, the angle is the same smell: that fix
                # removes it altogether. An angle of vectors not visibly unit that the code only
                # feeds to sines (a slerp's weights) is left alone.
                if form == "unit" and (_only_under_trig(ctx, node) or not _kinds_agree(ctx, m) or
                                       _quaternion(ctx, m.bindings["a"]) or _quaternion(ctx, m.bindings["b"])):
                    break  # a slerp's weights; operands the types say differ; the angle of rotations
                if not _angle_goes_elsewhere(ctx, node):
                    finding = self._finding(ctx, m, form)
                    if finding is not None:
                        yield finding
                break

    def _finding(self, ctx: FileContext, m: Match, form: str) -> Finding | None:
        a, b = m.bindings["a"], m.bindings["b"]
        acos_spelling = m.spelling
        # The dot may come through a project function (`normdot(a, b)`: dot over the lengths).
        dot_info = next((info for _, info in m.calls if info.name == "dot"), None) or \
            next((info for _, info in m.calls if info.entry is not None), None)
        if dot_info is None:
            return None
        norm_info = next((info for _, info in m.calls if info.name == "normalize"), None)
        dims = {_vector_kind(ctx, a), _vector_kind(ctx, b)} - {0}
        dim = dims.pop() if len(dims) == 1 else 0
        if form == "normalized" and norm_info is not None:
            a_code = self._normalized(ctx, a, norm_info)
            b_code = self._normalized(ctx, b, norm_info)
        else:
            a_code, b_code = text(a), text(b)
        atan2 = spelled("atan2", acos_spelling, ctx)
        if dot_info.spelling.method:
            ra, rb = wrap(a_code, precedence(a) if a_code == text(a) else 16, 15), b_code
            dot_name, cross_name, length_name = _METHOD_SPELLINGS.get(dot_info.raw, ("dot", "cross", "norm"))
            dot = f"{ra}.{dot_name}({rb})"
            cross_len = f"{ra}.{cross_name}({rb}).{length_name}()"
        else:
            dot = f"{spelled('dot', dot_info.spelling, ctx)}({a_code}, {b_code})"
            cross_len = f"{spelled('length', dot_info.spelling, ctx)}({spelled('cross', dot_info.spelling, ctx)}({a_code}, {b_code}))"
        code = " ".join(text(m.node).split())
        if dim == 2:
            pa, pb = wrap(a_code, 16, 15), wrap(b_code, 16, 15)
            perp = f"{pa}.x * {pb}.y - {pa}.y * {pb}.x"
            absolute = spelled("abs", acos_spelling, ctx)
            if ctx.dialect.c_suffixes and acos_spelling.prefix not in ("std::", "glm::"):
                absolute = "fabs" + acos_spelling.suffix
            content = f"{atan2}({absolute}({perp}), {dot})"
            level, reason = UNSAFE, "2D vectors: the perp-dot reads the components .x and .y, which the type is assumed to have"
        elif dim == 3 and dot_info.spelling.method and \
                _METHOD_FAMILY.get(dot_info.raw, "eigen") not in (_operand_family(ctx, a), _operand_family(ctx, b)):
            content = f"{atan2}({cross_len}, {dot})"
            fix = ctx.display_only(f"Replace with `{content}`",
                                   "the rewrite calls the cross product and length methods as Eigen, Ogre or Urho3D spell "
                                   "them; the vectors' type is not known to be of that library")
            return ctx.finding(self, m.node, self._message(code, content), fix)
        elif dim == 3 and (missing := self._missing(ctx, dot_info, cross_len)):
            content = f"{atan2}({cross_len}, {dot})"
            names = " or ".join(f"`{n}`" for n in missing)
            fix = ctx.display_only(f"Replace with `{content}`",
                                   f"the rewrite calls {names}, which this file neither declares nor gets from a "
                                   "known library")
            return ctx.finding(self, m.node, self._message(code, content), fix)
        elif dim == 3:
            content = f"{atan2}({cross_len}, {dot})"
            level, reason = (SAFE, _RANGE_NORMALIZED) if form == "normalized" else (UNSAFE, _RANGE)
            if form == "unit":
                level, reason = UNSAFE, _UNIT
            if form == "normalized" and norm_info is not None and norm_info.spelling.method:
                level, reason = UNSAFE, _ZERO_METHOD
            elif any(info.name in ("clamp", "min", "max", "fmin", "fmax") for _, info in m.calls):
                level, reason = UNSAFE, _ZERO_CLAMP
            elif any(seen.clamp is not None for seen in m.through):
                level, reason = UNSAFE, _IF_CLAMP
        else:
            content = f"{atan2}({cross_len}, {dot})"
            fix = ctx.display_only(f"Replace with `{content}`",
                                   "the vectors' dimension is not known from their declared types: the cross product may not exist "
                                   "for them (for unit vectors of any dimension, quaternions too, "
                                   "`2 * atan2(length(a - b), length(a + b))` is accurate as well)")
            return ctx.finding(self, m.node, self._message(code, content), fix)
        fix = ctx.replacement(m, content, level, f"Replace with `{content}`", reason)
        return ctx.finding(self, m.node, self._message(code, content), fix)

    @staticmethod
    def _missing(ctx: FileContext, dot_info: Callee, cross_len: str) -> list[str]:
        """The functions of the rewrite (its cross and length) that may not exist for the code:
        none for methods of a library (Eigen's `.cross().norm()`), a library's or a shading
        language's functions; otherwise those this file does not declare."""
        if dot_info.spelling.method or dot_info.spelling.family or dot_info.spelling.prefix in ("glm::",) or \
                not ctx.dialect.c_suffixes:
            return []
        names = re.findall(r"([A-Za-z_][\w:]*)\s*\(", cross_len)
        declared = ctx.facts.writing_params
        return [n for n in names if n.split("::")[-1] not in declared and not n.startswith(("glm::", "std::"))]

    def _glm_angle(self, ctx: FileContext, node: Node) -> Finding | None:
        """`glm::angle(a, b)` (glm/gtx/vector_angle.inl): acos(clamp(dot(a, b), -1, 1))."""
        info = ctx.matcher.callee(node)
        if "".join(info.raw.split()) != "glm::angle" or len(info.args) != 2:
            return None
        a, b = info.args
        dims = {_vector_kind(ctx, a), _vector_kind(ctx, b)} - {0}
        if dims != {3} or _angle_goes_elsewhere(ctx, node):
            return None
        a_code, b_code = text(a), text(b)
        content = f"glm::atan(glm::length(glm::cross({a_code}, {b_code})), glm::dot({a_code}, {b_code}))"
        m = Match(node, {"a": a, "b": b})
        fix = ctx.replacement(m, content, UNSAFE, f"Replace with `{content}`", _GLM_ANGLE)
        code = " ".join(text(node).split())
        message = (f"Angle between vectors via acos: `{code}` is acos(clamp(dot(a, b), -1, 1)) inside glm, which "
                   f"loses accuracy near 0 and π; use `{content}`")
        return ctx.finding(self, node, message, fix)

    @staticmethod
    def _normalized(ctx: FileContext, v: Node, info) -> str:
        if info.spelling.method:
            return f"{wrap(text(v), precedence(v), 15)}.normalized()"
        return f"{spelled('normalize', info.spelling, ctx)}({text(v)})"

    @staticmethod
    def _message(code: str, content: str) -> str:
        short = content if len(content) <= 80 else content[:79] + "…"
        return (f"Angle between vectors via acos: `{code}` loses accuracy near 0 and π (acos is "
                f"ill-conditioned at ±1); use `{short}`")


# --- NT303 ------------------------------------------------------------------------------------


class AtanOfRatio(Rule):
    """## What it does
    Finds the one-argument `atan` of a quotient, `atan(y / x)`, where the denominator is not a
    constant.

    ## Why is this bad?
    `atan(y / x)` lies in (-π/2, π/2): it cannot tell (x, y) from (-x, -y), and it divides by
    zero at x = 0. `atan2(y, x)` gives the angle of the point over the whole circle,
    (-π, π], and is defined at x = 0. When the code means the direction of a vector, atan2 is
    the right function; when it means a slope it is not.

    ## Example
    ```c
    float heading = atanf(v.y / v.x);
    ```

    ## Use instead
    ```c
    float heading = atan2f(v.y, v.x);
    ```
    GLSL spells it as the two-argument `atan(y, x)`.

    ## Fix safety
    Display-only: the result changes by π in the left half-plane (x < 0), so which one the code
    wants cannot be known from the code.
    """

    code = "NT303"
    name = "atan-of-ratio"
    summary = "`atan(y/x)` → `atan2(y, x)` (display-only: the quadrant changes)"
    needs = (b"atan", b"atan2")
    display_only = True

    def check(self, ctx: FileContext) -> Iterator[Finding]:
        for node in ctx.calls("atan"):
            info = ctx.matcher.callee(node)
            if len(info.args) != 1:
                continue
            arg = strip_parens(info.args[0])
            if arg.type != "binary_expression" or binary_operator(arg) != "/":
                continue
            y, x = arg.child_by_field_name("left"), arg.child_by_field_name("right")
            if y is None or x is None or constant_of(ctx, x) is not None:
                continue
            y, x = strip_parens(y), strip_parens(x)
            outer = _consumer(node)
            if outer is not None and outer.type == "argument_list" and outer.parent is not None and \
                    callee(outer.parent, ctx.dialect).name in _FORWARD:
                continue  # sin/cos/tan of it: NT102 rewrites the whole
            atan2 = spelled("atan2", info.spelling, ctx)
            content = f"{atan2}({wrap(text(y), precedence(y), PREC_ASSIGN)}, {wrap(text(x), precedence(x), PREC_ASSIGN)})"
            code = " ".join(text(node).split())
            message = (f"atan of a ratio: `{code}` lies in (-π/2, π/2) and divides by zero at x = 0; "
                       f"`{content}` gives the full circle (-π, π] — the result changes by π where x < 0")
            fix = ctx.display_only(f"Replace with `{content}`",
                                   "the quadrant changes for x < 0: whether the code wants the direction or the slope cannot be known")
            yield ctx.finding(self, node, message, fix)
