"""Trig of a linear combination of inverse-trig values, in one normal form.

`std::sin(1.5707963f - std::acos(c))` is `cos(acos(c))`, which is `c`: sin and cos of
θ + k·π/2 are ±sin θ or ±cos θ, and sin, cos and tan of −θ are −sin θ, cos θ and −tan θ. The
argument of a sin/cos/tan call is read as Σ cᵢ·fᵢ(…) + C, where each fᵢ is acos, asin, atan or
atan2 (through locals and library spellings), each cᵢ a rational number and C a constant; C must
be a multiple of π/2, written with names of π (`M_PI_2`, `glm::half_pi<float>()`, `PI / 2`) or
as a number that rounds to one (`1.5707963f` is π/2 to float). The call is then
`sign · g(Σ cᵢ·$i)` with g one of sin, cos, tan and the first coefficient positive: the form the
rules' rewrite tables are written in (rules/round_trips.py), so one table serves every spelling,
and the verification harness proves the table (verify/plan.py), not this module.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING

from tree_sitter import Node

from .constants import constant_of, pi_rounded
from .dataflow import SeenThrough
from .syntax import binary_operator, strip_parens

if TYPE_CHECKING:
    from .patterns import P
    from .rule import FileContext

INVERSES = frozenset({"acos", "asin", "atan", "atan2"})
_FORWARD = frozenset({"sin", "cos", "tan"})
_MAX_DEPTH = 24
_MAX_TERMS = 2
# A number within this relative distance of k·π/2 is taken as meant to be it (1.5707963 is π/2
# to 8 digits); whether the rewrite is then safe depends on how it rounds (see Offset).
_NEAR = 1e-6


@dataclass
class _Sum:
    terms: list[tuple[Fraction, Node]] = field(default_factory=list)  # (coefficient, inverse call)
    constant: float = 0.0  # the constant part as the code computes it
    pi: Fraction | None = Fraction(0)  # the constant part as an exact multiple of π, when known
    float32: bool = True  # every constant in it is float


@dataclass(frozen=True)
class NormalForm:
    """`sign · function(Σ coefficients[i]·$i)` with `$i` = `calls[i]`."""

    sign: int  # +1 or -1
    function: str  # sin, cos or tan
    coefficients: tuple[Fraction, ...]
    calls: tuple[Node, ...]  # the inverse-trig calls, in order
    quarter_turns: int  # the offset that was folded in, in units of π/2 (0 when none; 4 for 2π)
    offset_rounding: str  # "" exact (names of π), "float"/"double": a number that rounds to it there
    through: tuple[SeenThrough, ...]

    @property
    def trivial(self) -> bool:
        """Nothing was folded: the code already has this shape (the plain patterns match it)."""
        return self.sign == 1 and self.quarter_turns == 0 and len(self.calls) == 1 and self.coefficients[0] in (
            Fraction(1), Fraction(2), Fraction(1, 2))

    @property
    def source(self) -> str:
        """The form as pattern source over `$0`, `$1`: `cos($0)`, `sin($0 / 2)`, `cos($0 - $1)`."""
        parts = []
        for i, c in enumerate(self.coefficients):
            magnitude = abs(c)
            term = f"${i}"
            if magnitude.denominator != 1:
                term = f"{term} / {magnitude.denominator}" if magnitude.numerator == 1 else \
                    f"{magnitude.numerator} * {term} / {magnitude.denominator}"
            elif magnitude != 1:
                term = f"{magnitude.numerator} * {term}"
            if i == 0:
                parts.append(term)
            else:
                parts.append(("- " if c < 0 else "+ ") + term)
        return f"{self.function}({' '.join(parts)})"

    def tree(self) -> "P":
        from .patterns import compile_expression

        return compile_expression(self.source)


def normal_form(ctx: "FileContext", call: Node) -> NormalForm | None:
    """The normal form of a sin/cos/tan call of a linear combination of inverse-trig values, or
    None when its argument is not one (or holds more than two inverse-trig values)."""
    info = ctx.matcher.callee(call)
    if info.name not in _FORWARD or len(info.args) != 1:
        return None
    through: list[SeenThrough] = []
    total = _linear(ctx, info.args[0], 0, through)
    if total is None or not total.terms or len(total.terms) > _MAX_TERMS:
        return None
    quarter, rounding = _quarter_turns(ctx, total, info)
    if quarter is None:
        return None
    function, sign = info.name, 1
    coefficients = [c for c, _ in total.terms]
    if coefficients[0] < 0:
        # f(-θ + kπ/2) = f(-(θ - kπ/2)): sin and tan are odd, cos even.
        coefficients = [-c for c in coefficients]
        quarter = -quarter
        if function in ("sin", "tan"):
            sign = -sign
    folded = quarter
    quarter %= 4
    if function == "tan":
        if quarter % 2:
            return None  # tan(θ + π/2) = -1/tan θ: not a form of the table
    elif quarter:
        # sin(θ + π/2) = cos θ, sin(θ + π) = -sin θ, sin(θ + 3π/2) = -cos θ; cos likewise.
        table = {("sin", 1): ("cos", 1), ("sin", 2): ("sin", -1), ("sin", 3): ("cos", -1),
                 ("cos", 1): ("sin", -1), ("cos", 2): ("cos", -1), ("cos", 3): ("sin", 1)}
        function, flip = table[(function, quarter)]
        sign *= flip
    return NormalForm(sign, function, tuple(coefficients), tuple(n for _, n in total.terms),
                      folded, rounding, tuple(through))


def _quarter_turns(ctx: "FileContext", total: _Sum, info: object) -> tuple[int | None, str]:
    """The constant part as k quarter turns, and how exactly the code wrote it."""
    if total.pi is not None:
        quarters = total.pi * 2
        if quarters.denominator != 1:
            return None, ""
        return int(quarters), ""
    if total.constant == 0.0:
        return 0, ""
    k = round(total.constant / (math.pi / 2))
    if k == 0 or abs(total.constant - k * math.pi / 2) > _NEAR * abs(k * math.pi / 2):
        return None, ""
    exact = Fraction(k, 2)
    if total.float32 and total.constant == pi_rounded(exact, "float"):
        return k, "float"
    if total.constant == pi_rounded(exact, "double"):
        return k, "double"
    return k, "approximate"


def _linear(ctx: "FileContext", node: Node | None, depth: int, through: list[SeenThrough]) -> _Sum | None:
    if node is None or depth > _MAX_DEPTH:
        return None
    node = strip_parens(node)
    for _ in range(8):
        if node.type != "identifier":
            break
        # An impure value too (`2 * atan(f(x)) - M_PI_2` with `f` unknown), when its impure part
        # is one call the fix can move into a local of its own (FileContext.hoist); an angle
        # whose impure parts are several (`atan2(m(i, 2), m(i, 1))`) is left to the plain
        # patterns, which read it as it is written.
        seen = ctx.facts.see_through(node, impure=True)
        if seen is None or (seen.impure and _impure_calls(ctx, seen.value) != 1):
            break
        if constant_of(ctx, node) is not None:
            break  # a named constant (`const float kHalfPi = …`) stays a constant
        through.append(seen)
        node = strip_parens(seen.value)
    if node.type == "call_expression":
        info = ctx.matcher.callee(node)
        if info.name in INVERSES and (info.entry is None or info.entry.transparent):
            return _Sum([(Fraction(1), node)])
    kind = node.type
    if kind == "unary_expression" and binary_operator(node) in ("-", "+"):
        inner = _linear(ctx, node.child_by_field_name("argument"), depth + 1, through)
        if inner is None or binary_operator(node) == "+":
            return inner
        return _scale(inner, Fraction(-1))
    if kind == "binary_expression":
        op = binary_operator(node)
        left, right = node.child_by_field_name("left"), node.child_by_field_name("right")
        if op in ("+", "-"):
            a = _linear(ctx, left, depth + 1, through)
            b = _linear(ctx, right, depth + 1, through)
            if a is None or b is None:
                return None
            return _add(a, _scale(b, Fraction(-1)) if op == "-" else b)
        if op in ("*", "/"):
            a = _linear(ctx, left, depth + 1, through)
            factor = _rational(ctx, right)
            if op == "*" and (a is None or not a.terms):
                # `2 * acos(x)`: the constant may stand on either side.
                factor_left = _rational(ctx, left)
                b = _linear(ctx, right, depth + 1, through)
                if factor_left is not None and b is not None and b.terms:
                    return _scale(b, factor_left)
            if a is not None and a.terms:
                if factor is None or (op == "/" and factor == 0):
                    return None
                return _scale(a, factor if op == "*" else 1 / factor)
            # A constant times a constant (`Pi / 2`): the evaluator below.
    constant = constant_of(ctx, node)
    if constant is None:
        return None
    return _Sum([], constant.value, constant.pi if constant.pi is not None else
                (Fraction(0) if constant.value == 0 else None), constant.float32)


def _impure_calls(ctx: "FileContext", value: Node) -> int:
    """How many calls in `value` may have side effects (one inside another counts once)."""
    from .syntax import iter_descendants

    facts = ctx.facts.facts_for(value)
    impure: list[Node] = []
    for sub in iter_descendants(value):
        if sub.type != "call_expression" or any(o.start_byte <= sub.start_byte and sub.end_byte <= o.end_byte
                                                 for o in impure):
            continue
        if facts is None or not facts.call_is_pure(sub):
            impure.append(sub)
    return len(impure) if impure else 1  # no call: another impure part (an assignment), one


def _rational(ctx: "FileContext", node: Node | None) -> Fraction | None:
    constant = constant_of(ctx, node) if node is not None else None
    return constant.rational if constant is not None else None


def _scale(s: _Sum, factor: Fraction) -> _Sum:
    return _Sum([(c * factor, n) for c, n in s.terms], s.constant * float(factor),
                s.pi * factor if s.pi is not None else (Fraction(0) if s.constant == 0 else None), s.float32)


def _add(a: _Sum, b: _Sum) -> _Sum:
    pi = a.pi + b.pi if a.pi is not None and b.pi is not None else None
    return _Sum(a.terms + b.terms, a.constant + b.constant, pi,
                (a.float32 or a.constant == 0) and (b.float32 or b.constant == 0))


__all__ = ["INVERSES", "NormalForm", "normal_form"]
