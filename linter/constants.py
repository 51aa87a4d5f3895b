"""The one constant evaluator: what a constant expression of the code computes, exactly.

Numbers (with their precision: `0.5f` is a float, `0.5` a double, a shader's `0.5` a float),
names of π and unit factors from the knowledge table (`M_PI_2`, `SIMD_PI`, `Math::HALF_PI`,
`XM_PIDIV4`, `UE_PI`, `b2_pi`, `bx::kPi`, …) and from the code (`#define PI 3.14159f`,
`const float kTau = 2 * M_PI;`, `constexpr`), library functions that are constants
(`glm::pi<float>()`, `glm::half_pi<T>()`), conversions (`radians(30.0)`, `Degree(30)`,
`FMath::DegreesToRadians(x)`), casts (`(float)x`, `float(x)`, `static_cast<float>(x)`, a typedef's
functional cast `Float(x)`) and + - * / of those. A constant that names π knows it exactly
(`pi` is a rational multiple of π, not only its rounded value), so a rule can tell π/2 written
as `M_PI_2` from 1.5707963 written out.

Also here: exact cos and sin of a binary value (60 digits, no libm), and rounding a real to a
precision toward a chosen side, which NT301 and NT203 fold their constants with.
"""

from __future__ import annotations

import math
import re
import struct
from dataclasses import dataclass
from decimal import Decimal, localcontext
from fractions import Fraction
from typing import TYPE_CHECKING

from tree_sitter import Node

from .languages import Spelling
from .syntax import binary_operator, iter_descendants, number_value, strip_parens, text

if TYPE_CHECKING:
    from collections.abc import Callable

    from .rule import FileContext

_DIGITS = 60
# π to 60 digits: the bound of acos's range, and the unit of radians()/degrees().
PI = Decimal("3.14159265358979323846264338327950288419716939937510582097494")
_MAX_DEPTH = 16


def f32(value: float) -> float:
    """`value` rounded to the nearest float32 (as a Python float, exactly)."""
    try:
        return struct.unpack("<f", struct.pack("<f", value))[0]
    except OverflowError:
        return math.copysign(math.inf, value)


def _f32_step(value: float, toward: float) -> float:
    """The float32 next to float32 `value` in the direction of `toward`."""
    if value == toward:
        return value
    bits = struct.unpack("<i", struct.pack("<f", value))[0]
    if value == 0.0:
        return math.copysign(struct.unpack("<f", struct.pack("<i", 1))[0], toward - value)
    up = (toward > value) == (value > 0)
    return struct.unpack("<f", struct.pack("<i", bits + (1 if up else -1)))[0]


def exact_cos(t: float) -> Decimal:
    """cos of the binary value `t`, to 60 digits (Taylor series after reduction to [0, π/2])."""
    return cos_decimal(Decimal(t))  # exact: every float is a finite binary fraction


def exact_sin(t: float) -> Decimal:
    """sin of the binary value `t`, to 60 digits: cos(t - π/2)."""
    with localcontext() as ctx:
        ctx.prec = _DIGITS + 10
        return cos_decimal(Decimal(t) - PI / 2)


def cos_decimal(x: Decimal) -> Decimal:
    with localcontext() as ctx:
        ctx.prec = _DIGITS + 10
        two_pi = 2 * PI
        x = abs(x) % two_pi
        sign = 1
        if x > PI:
            x = two_pi - x
        if x > PI / 2:
            x, sign = PI - x, -1
        total, term, k = Decimal(1), Decimal(1), 0
        while abs(term) > Decimal(10) ** -(_DIGITS + 5):
            k += 2
            term = -term * x * x / (k * (k - 1))
            total += term
        return +(sign * total)


def rounded(value: Decimal, precision: str, direction: str = "nearest") -> float:
    """`value` in float32 or float64, rounded to nearest, "down" or "up"."""
    near = float(value)
    if precision == "float":
        near = f32(near)
        step: Callable[[float, float], float] = _f32_step
    else:
        step = math.nextafter
    if direction == "down" and Decimal(near) > value:
        near = step(near, -math.inf)
    elif direction == "up" and Decimal(near) < value:
        near = step(near, math.inf)
    return near


def pi_rounded(multiple: Fraction, precision: str) -> float:
    """multiple·π rounded to nearest in `precision` ("float" or "double")."""
    with localcontext() as ctx:
        ctx.prec = _DIGITS + 10
        exact = PI * Decimal(multiple.numerator) / Decimal(multiple.denominator)
    return rounded(exact, "float" if precision == "float" else "double")


def literal(value: float, precision: str, ctx: "FileContext") -> str:
    """The shortest literal that reads back as exactly `value` in the code's precision:
    `0.99500418f` in C float code, `0.99500418` in GLSL, `0.99500416527802582` for double."""
    if precision == "float":
        for digits in range(6, 10):
            s = f"{value:.{digits}g}"
            if f32(float(s)) == value:
                break
    else:
        s = repr(value)
    if "e" not in s and "." not in s and "inf" not in s:
        s += ".0"
    if precision == "float" and ctx.dialect.c_suffixes:
        return s + "f"
    if precision == "double" and ctx.dialect.name == "glsl":
        return s + "lf"
    return s


# --- constant expressions -----------------------------------------------------------------


@dataclass(frozen=True)
class Constant:
    value: float  # as the code computes it (a float32 value when `float32`)
    float32: bool  # every literal and name in it is float (a `f` suffix, or a shader without `lf`)
    # The exact value as a rational multiple of π, when the expression is built from names of π
    # and exact numbers (`M_PI_2`, `2 * glm::pi<float>()`, `PI / 4`): the value it means.
    pi: Fraction | None = None
    # The exact value when it is a rational number (`0.5`, `2`, `180`), else None.
    rational: Fraction | None = None


def constant_of(ctx: "FileContext", node: Node | None) -> Constant | None:
    """The value of a constant expression (see the module's docstring); None when it is not
    constant."""
    return _Evaluator(ctx).value(node, 0)


class _Evaluator:
    def __init__(self, ctx: "FileContext") -> None:
        self.ctx = ctx
        self.foreign = 0  # inside a macro's body: nodes of another tree, not looked up in the file
        from .knowledge import for_language

        self.known = for_language(ctx.dialect.name)

    def value(self, node: Node | None, depth: int) -> Constant | None:
        if node is None or depth > _MAX_DEPTH:
            return None
        node = self.ctx.matcher.resolved(node) if not self.foreign else strip_parens(node)
        number = number_value(node)
        if number is not None:
            raw = text(node).lower().replace("'", "")
            is_float = (raw.endswith("f") and not raw.startswith("0x")) or raw.endswith("h") or \
                (not self.ctx.dialect.c_suffixes and not raw.endswith("lf"))
            exact = _rational_literal(raw)
            return Constant(f32(number) if is_float else number, is_float, None, exact)
        kind = node.type
        if kind in ("identifier", "qualified_identifier"):
            return self._name(node, depth)
        if kind == "unary_expression" and binary_operator(node) in ("-", "+"):
            inner = self.value(node.child_by_field_name("argument"), depth + 1)
            if inner is None or binary_operator(node) == "+":
                return inner
            return Constant(-inner.value, inner.float32, -inner.pi if inner.pi is not None else None,
                            -inner.rational if inner.rational is not None else None)
        if kind == "binary_expression" and binary_operator(node) in ("+", "-", "*", "/"):
            a = self.value(node.child_by_field_name("left"), depth + 1)
            b = self.value(node.child_by_field_name("right"), depth + 1)
            if a is None or b is None:
                return None
            return _combine(binary_operator(node), a, b)
        if kind == "cast_expression":
            inner = self.value(node.child_by_field_name("value"), depth + 1)
            type_node = node.child_by_field_name("type")
            return _cast(inner, text(type_node) if type_node is not None else "")
        if kind == "call_expression":
            return self._call(node, depth)
        return None

    def _name(self, node: Node, depth: int) -> Constant | None:
        name = re.sub(r"\s+", "", text(node))
        if node.type == "identifier":
            # The code's own definitions first: a project's `#define PI 3.14159f` is its PI.
            seen = self.ctx.facts.see_through(node) if not self.foreign else None
            if seen is not None:
                return self.value(seen.value, depth + 1)
            macro = self.ctx.facts.macro(name)
            if macro is not None:
                self.foreign += 1
                try:
                    return self.value(macro, depth + 1)
                finally:
                    self.foreign -= 1
        if "::" not in name:
            # A name of π another file of the run defines (`#define M_HALFPI M_PI_2` in a
            # project header): linter/summaries.py reads it as a summary of arity 0.
            summary = self.ctx.summaries.get(name)
            if summary is not None and summary.arity == 0:
                return self._meaning(summary.expands, (), depth, False)
        known = self.known.constants.get(name) or self.known.constants.get(name.split("::")[-1])
        if known is not None:
            is_float = known.type in ("float",) or name.endswith(("f", "_F"))
            value = known.value
            return Constant(f32(value) if is_float else value, is_float, known.pi,
                            Fraction(str(known.number)) if known.number is not None and known.pi is None
                            and float(known.number).is_integer() else None)
        return None

    def _call(self, node: Node, depth: int) -> Constant | None:
        info = self.ctx.matcher.callee(node) if not self.foreign else _foreign_callee(self.ctx, node)
        fn = node.child_by_field_name("function")
        if info.name in ("radians", "degrees") and len(info.args) == 1:
            c = self.value(info.args[0], depth + 1)
            if c is None:
                return None
            return _convert(c, info.name)
        if info.entry is not None:
            return self._meaning(info.entry.expands, info.args, depth, _float_template(fn))
        cast = _cast_target(self.ctx, node)
        if cast is not None and len(info.args) == 1:
            return _cast(self.value(info.args[0], depth + 1), cast)
        return None

    def _meaning(self, expands: str, args: tuple[Node, ...], depth: int, is_float: bool) -> Constant | None:
        """A library function's `expands` over constant arguments (`DegreesToRadians($0)`)."""
        from .knowledge import parse_pi_value

        if "$" not in expands:
            try:
                pi, number = parse_pi_value(expands)
            except ValueError:
                return None
            value = float(pi) * math.pi if pi is not None else float(number or 0.0)
            return Constant(f32(value) if is_float else value, is_float, pi, None)
        values: list[Constant] = []
        for arg in args:
            c = self.value(arg, depth + 1)
            if c is None:
                return None
            values.append(c)
        from .patterns import PatternError, expansion_of

        try:
            tree = expansion_of(expands)
        except PatternError:
            return None
        return _meaning_value(tree, values)


def _meaning_value(tree: object, env: list[Constant]) -> Constant | None:
    """A knowledge or summary meaning (a pattern tree over $0, $1, …) at constant arguments."""
    # getattr: `tree` is a patterns.P, typed object here, and its fields are read untyped (Any).
    kind, value, children = getattr(tree, "kind"), getattr(tree, "value"), getattr(tree, "children")  # noqa: B009
    if kind == "mv":
        index = int(str(value))
        return env[index] if index < len(env) else None
    if kind == "num":
        number = float(value)
        return Constant(number, True, None, Fraction(str(number)) if number == number else None)
    if kind == "id":
        return Constant(math.pi, True, Fraction(1), None) if value == "pi" else None
    parts = [_meaning_value(c, env) for c in children]
    if any(p is None for p in parts):
        return None
    if kind == "unary" and value == "-":
        c = parts[0]
        assert c is not None
        return Constant(-c.value, c.float32, -c.pi if c.pi is not None else None,
                        -c.rational if c.rational is not None else None)
    if kind == "bin" and value in ("+", "-", "*", "/"):
        a, b = parts
        assert a is not None and b is not None
        # Numbers in a meaning take the precision of the arguments they meet.
        a = Constant(a.value, a.float32 and b.float32 if not env else a.float32, a.pi, a.rational)
        out = _combine(str(value), a, b)
        if out is not None and env:
            out = Constant(out.value, all(e.float32 for e in env), out.pi, out.rational)
        return out
    if kind == "call" and value in ("radians", "degrees") and len(parts) == 1:
        c = parts[0]
        assert c is not None
        return _convert(c, str(value))
    return None


def _foreign_callee(ctx: "FileContext", node: Node):
    from .syntax import callee

    return callee(node, ctx.dialect)


def _rational_literal(raw: str) -> Fraction | None:
    body = re.sub(r"(?i)(?:lf|hf|f|h|l|u|ul|ull|ll)$", "", raw)
    if body.startswith("0x"):
        try:
            return Fraction(int(body, 16))
        except ValueError:
            return None
    try:
        return Fraction(body)
    except (ValueError, ZeroDivisionError):
        return None


def _combine(op: str, a: Constant, b: Constant) -> Constant | None:
    if op == "/" and b.value == 0:
        return None
    both = a.float32 and b.float32
    value = {"+": a.value + b.value, "-": a.value - b.value, "*": a.value * b.value}.get(op)
    if value is None:
        value = a.value / b.value
    pi: Fraction | None = None
    rational: Fraction | None = None
    if a.rational is not None and b.rational is not None:
        if op == "/" and b.rational == 0:
            return None
        rational = {"+": a.rational + b.rational, "-": a.rational - b.rational,
                    "*": a.rational * b.rational}.get(op, a.rational / b.rational if b.rational else None)
    elif op in ("+", "-") and a.pi is not None and b.pi is not None:
        pi = a.pi + b.pi if op == "+" else a.pi - b.pi
    elif op == "*" and a.pi is not None and b.rational is not None:
        pi = a.pi * b.rational
    elif op == "*" and b.pi is not None and a.rational is not None:
        pi = b.pi * a.rational
    elif op == "/" and a.pi is not None and b.rational is not None and b.rational != 0:
        pi = a.pi / b.rational
    return Constant(f32(value) if both else value, both, pi, rational)


def _convert(c: Constant, name: str) -> Constant:
    if name == "radians":
        value = c.value * math.pi / 180
        pi = c.rational / 180 if c.rational is not None else (None if c.pi is None else None)
        return Constant(f32(value) if c.float32 else value, c.float32, pi, None)
    value = c.value * 180 / math.pi
    rational = c.pi * 180 if c.pi is not None else None
    return Constant(f32(value) if c.float32 else value, c.float32, None, rational)


_FLOAT_TYPES = re.compile(r"^(?:const\s+)?(?:float|half|GLfloat|f32|Float)$")
_DOUBLE_TYPES = re.compile(r"^(?:const\s+)?(?:double|long double|GLdouble|f64|Double)$")


def _cast(c: Constant | None, type_text: str) -> Constant | None:
    if c is None:
        return None
    plain = " ".join(type_text.split())
    if _FLOAT_TYPES.match(plain):
        return Constant(f32(c.value), True, c.pi, c.rational)
    if _DOUBLE_TYPES.match(plain):
        return Constant(c.value, False, c.pi, c.rational)
    return None


def _cast_target(ctx: "FileContext", call: Node) -> str | None:
    """The floating type a call converts to: `float(x)`, `static_cast<float>(x)`, a typedef's
    functional cast `Float(x)` (`typedef float Float;` in the file), a library's scalar type
    (`btScalar(x)`, `Real(x)`)."""
    fn = call.child_by_field_name("function")
    if fn is None:
        return None
    raw = text(fn).replace(" ", "")
    m = re.match(r"^static_cast<(.+)>$", raw)
    if m is not None:
        return m.group(1)
    if fn.type in ("primitive_type", "type_identifier", "identifier"):
        if raw in ("float", "double", "half"):
            return raw
        underlying = ctx.facts.typedef(raw)
        if underlying is not None:
            return underlying
        from .knowledge import for_language

        known = for_language(ctx.dialect.name).types.get(raw)
        if known is not None and known.kind == "scalar":
            is_ = str(known.data.get("is", ""))
            return is_ if is_ in ("float", "double") else None
    return None


def _float_template(fn: Node | None) -> bool:
    return fn is not None and "<float>" in text(fn).replace(" ", "")


# --- precision ------------------------------------------------------------------------------


def precision_of(ctx: "FileContext", spelling: Spelling, operand: Node) -> str:
    """"float", "double" or "long double": the type the call computes in.

    C's plain `acos` is the double function even in C++ (g++ calls acos for a float
    argument), `acosf` is float; `std::`/`glm::` overloads and shader built-ins follow the
    operand's declared type."""
    if spelling.suffix == "f" or spelling.fast:
        return "float"
    if spelling.suffix == "l":
        return "long double"
    if ctx.is_double(operand):
        return "double"
    if not ctx.dialect.c_suffixes:  # shaders: float unless declared double
        return "float"
    if spelling.prefix in ("std::", "glm::", "metal::", "sycl::"):
        return "float" if reads_float(ctx, operand) else "double"
    return "double"


def reads_float(ctx: "FileContext", node: Node) -> bool:
    for sub in iter_descendants(node):
        if sub.type == "identifier":
            var = ctx.facts.variable_of(sub)
            if var is not None and re.search(r"\bfloat|\bvec\d|glm::vec|Vector\df|Matrix\df|\bhalf", var.type_text):
                return True
    return False


__all__ = [
    "Constant", "PI", "cos_decimal", "constant_of", "exact_cos", "exact_sin", "f32", "literal", "pi_rounded", "precision_of",
    "reads_float", "rounded",
]
