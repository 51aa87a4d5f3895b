"""A rewrite's two sides, as the rule writes them, evaluated three ways.

A rule states each rewrite once, as source text with metavariables: the pattern
`sin(acos($x))` and the template `sqrt((1 - $x) * (1 + $x))` (rules/round_trips.py). Those
same strings are what the verification evaluates, so what is proven is what ships. Both sides
use a tiny common subset of C and GLSL — calls, `+ - * /`, unary minus, numbers, parentheses,
and a vector constructor `$T(a, b)` — which is also valid Python syntax once `$x` becomes `x`.

The expression is parsed once with Python's `ast` and evaluated by a backend:

- `SympyBackend`: exact numbers (`0.5` is 1/2), for the symbolic identity;
- `MpmathBackend`: one point at a time, at the working precision of mpmath (the ground truth);
- `NumpyBackend(float32 | float64)`: whole arrays, every operation rounded to that precision,
  as C with `float` / `double` operands (no contraction into FMA, no wider intermediates).

The vocabulary is the canonical names of notrig's dialect table. Those without an exact
counterpart in numpy are modelled by what they are defined as, rounded step by step:
`inversesqrt(v)` as `1 / sqrt(v)` (two roundings: GLSL only promises "about 2 ulp"),
`length(vec2(a, b))` as `sqrt(a*a + b*b)`, `normalize(v)` as `v / length(v)`; `hypot` is
numpy's (libm's), which does not over- or underflow; `fma(a, b, c)` is a*b + c rounded once
(numpy has no fma: float32 goes through float64, where a*b of two floats is exact; float64
through exact rationals, one point at a time).
"""

from __future__ import annotations

import ast
import math
import re
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Callable, Mapping, Protocol

import mpmath
import numpy as np
import sympy

_METAVARIABLE = re.compile(r"\$([A-Za-z_]\w*)")
# A metavariable in call position is a type (`$T(a, b)`: Vec2, glm::vec2, float2): a vector.
_TYPE_CALL = re.compile(r"\$[A-Z]\w*\s*\(")
# Names the dialect table writes that are type constructors, not functions.
_VECTOR_TYPES = frozenset({"vec2", "float2", "dvec2", "double2"})


class VerificationError(Exception):
    """An expression outside the subset the harness can evaluate."""


@dataclass(frozen=True)
class Expression:
    """One side of a rewrite: `source` as the rule writes it, `variables` in order of appearance."""

    source: str
    tree: ast.expr = field(repr=False, compare=False)
    variables: tuple[str, ...]

    @classmethod
    def parse(cls, source: str) -> "Expression":
        python = _TYPE_CALL.sub("vector(", source)
        python = _METAVARIABLE.sub(lambda m: m.group(1), python)
        python = re.sub(r"\b\w+::", "", python)  # std::sqrt, glm::vec2: the name is what counts
        try:
            tree = ast.parse(python, mode="eval").body
        except SyntaxError as error:
            raise VerificationError(f"cannot read {source!r} as an expression: {error.msg}") from error
        names: list[str] = []
        for node in ast.walk(tree):
            if isinstance(node, ast.Name) and node.id not in names and not _is_callee(tree, node):
                names.append(node.id)
        # Keep the order in which they appear in the source ($y before $x in atan2($y, $x)).
        order = sorted(names, key=lambda n: source.find("$" + n) if "$" + n in source else len(source))
        return cls(source, tree, tuple(order))

    def evaluate(self, backend: "Backend", values: Mapping[str, Any]) -> Any:
        return _Evaluator(backend, values).visit(self.tree)

    @property
    def is_vector(self) -> bool:
        return isinstance(self.tree, ast.Call) and _callee_name(self.tree) in ({"vector"} | _VECTOR_TYPES)

    def functions(self) -> frozenset[str]:
        return frozenset(_callee_name(n) for n in ast.walk(self.tree) if isinstance(n, ast.Call))


def _is_callee(tree: ast.expr, name: ast.Name) -> bool:
    return any(isinstance(n, ast.Call) and n.func is name for n in ast.walk(tree))


def _callee_name(call: ast.Call) -> str:
    if isinstance(call.func, ast.Name):
        return call.func.id
    raise VerificationError(f"unsupported callee in {ast.unparse(call)!r}")


class Backend(Protocol):
    def number(self, text: str) -> Any: ...
    def function(self, name: str) -> Callable[..., Any]: ...


class _Evaluator(ast.NodeVisitor):
    def __init__(self, backend: Backend, values: Mapping[str, Any]) -> None:
        self.backend, self.values = backend, values

    def visit_Constant(self, node: ast.Constant) -> Any:
        if not isinstance(node.value, (int, float)):
            raise VerificationError(f"unsupported constant {node.value!r}")
        return self.backend.number(repr(node.value))

    def visit_Name(self, node: ast.Name) -> Any:
        try:
            return self.values[node.id]
        except KeyError:
            raise VerificationError(f"no value for ${node.id}") from None

    def visit_UnaryOp(self, node: ast.UnaryOp) -> Any:
        operand = self.visit(node.operand)
        if isinstance(node.op, ast.USub):
            return _map(lambda v: -v, operand)
        if isinstance(node.op, ast.UAdd):
            return operand
        raise VerificationError(f"unsupported operator in {ast.unparse(node)!r}")

    def visit_BinOp(self, node: ast.BinOp) -> Any:
        left, right = self.visit(node.left), self.visit(node.right)
        ops: dict[type, Callable[[Any, Any], Any]] = {
            ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b,
            ast.Mult: lambda a, b: a * b, ast.Div: lambda a, b: a / b,
        }
        op = ops.get(type(node.op))
        if op is None:
            raise VerificationError(f"unsupported operator in {ast.unparse(node)!r}")
        if isinstance(left, tuple) or isinstance(right, tuple):
            return _componentwise(op, left, right)
        return op(left, right)

    def visit_Call(self, node: ast.Call) -> Any:
        name = _callee_name(node)
        args = [self.visit(a) for a in node.args]
        if name == "vector" or name in _VECTOR_TYPES:
            return tuple(args)
        return self.backend.function(name)(*args)

    def generic_visit(self, node: ast.AST) -> Any:
        raise VerificationError(f"unsupported syntax {ast.unparse(node)!r}")


def _map(fn: Callable[[Any], Any], value: Any) -> Any:
    return tuple(fn(v) for v in value) if isinstance(value, tuple) else fn(value)


def _componentwise(op: Callable[[Any, Any], Any], a: Any, b: Any) -> tuple:
    if isinstance(a, tuple) and isinstance(b, tuple):
        return tuple(op(x, y) for x, y in zip(a, b))
    if isinstance(a, tuple):
        return tuple(op(x, b) for x in a)
    return tuple(op(a, y) for y in b)


def _length(sqrt: Callable[[Any], Any]) -> Callable[[Any], Any]:
    def length(v: Any) -> Any:
        if not isinstance(v, tuple):
            return abs(v)
        total = v[0] * v[0]
        for c in v[1:]:
            total = total + c * c
        return sqrt(total)
    return length


def _normalize(length: Callable[[Any], Any]) -> Callable[[Any], Any]:
    def normalize(v: Any) -> Any:
        n = length(v)
        return tuple(c / n for c in v) if isinstance(v, tuple) else v / n
    return normalize


# Spellings the rules' patterns and templates use for the same canonical function.
_ALIASES = {"rsqrt": "inversesqrt"}


class SympyBackend:
    """Exact: numbers become rationals, functions sympy's."""

    def number(self, text: str) -> Any:
        return sympy.Rational(text)

    def function(self, name: str) -> Callable[..., Any]:
        name = _ALIASES.get(name, name)
        table: dict[str, Callable[..., Any]] = {
            "sin": sympy.sin, "cos": sympy.cos, "tan": sympy.tan,
            "asin": sympy.asin, "acos": sympy.acos, "atan": sympy.atan, "atan2": sympy.atan2,
            "sqrt": sympy.sqrt, "inversesqrt": lambda v: 1 / sympy.sqrt(v),
            "hypot": lambda a, b: sympy.sqrt(a * a + b * b), "fma": lambda a, b, c: a * b + c,
        }
        table["length"] = _length(sympy.sqrt)
        table["normalize"] = _normalize(table["length"])
        if name not in table:
            raise VerificationError(f"sympy backend: no function {name!r}")
        return table[name]


class MpmathBackend:
    """The ground truth: one point, at mpmath's working precision (set by the caller)."""

    def number(self, text: str) -> Any:
        return mpmath.mpf(text)

    def function(self, name: str) -> Callable[..., Any]:
        name = _ALIASES.get(name, name)
        table: dict[str, Callable[..., Any]] = {
            "sin": mpmath.sin, "cos": mpmath.cos, "tan": mpmath.tan,
            "asin": mpmath.asin, "acos": mpmath.acos, "atan": mpmath.atan, "atan2": mpmath.atan2,
            "sqrt": mpmath.sqrt, "inversesqrt": lambda v: 1 / mpmath.sqrt(v), "hypot": mpmath.hypot,
            "fma": lambda a, b, c: a * b + c,
        }
        table["length"] = _length(mpmath.sqrt)
        table["normalize"] = _normalize(table["length"])
        if name not in table:
            raise VerificationError(f"mpmath backend: no function {name!r}")
        return table[name]


@dataclass(frozen=True)
class NumpyBackend:
    """Arrays of one precision; numbers are converted to it, every operation rounds to it."""

    dtype: type

    def number(self, text: str) -> Any:
        return self.dtype(float(text))

    def function(self, name: str) -> Callable[..., Any]:
        name = _ALIASES.get(name, name)
        one = self.dtype(1)
        table: dict[str, Callable[..., Any]] = {
            "sin": np.sin, "cos": np.cos, "tan": np.tan,
            "asin": np.arcsin, "acos": np.arccos, "atan": np.arctan, "atan2": np.arctan2,
            "sqrt": np.sqrt, "inversesqrt": lambda v: one / np.sqrt(v), "hypot": np.hypot,
            "fma": self._fma,
        }
        table["length"] = _length(np.sqrt)
        table["normalize"] = _normalize(table["length"])
        if name not in table:
            raise VerificationError(f"numpy backend: no function {name!r}")
        return table[name]


    def _fma(self, a: Any, b: Any, c: Any) -> np.ndarray:
        a, b, c = np.broadcast_arrays(*(np.asarray(v, dtype=self.dtype) for v in (a, b, c)))
        if self.dtype == np.float32:
            wide = a.astype(np.float64) * b.astype(np.float64) + c.astype(np.float64)
            return wide.astype(np.float32)
        exact = [float(Fraction(float(p)) * Fraction(float(q)) + Fraction(float(r))) if np.isfinite(p * q + r)
                 else p * q + r for p, q, r in zip(a.ravel(), b.ravel(), c.ravel())]
        return np.array(exact, dtype=self.dtype).reshape(a.shape)


def eps(dtype: type) -> float:
    return float(np.finfo(dtype).eps)


def largest_safe_square(dtype: type) -> float:
    """The largest magnitude whose square does not overflow (1.8e19 in float32)."""
    return math.sqrt(float(np.finfo(dtype).max))
