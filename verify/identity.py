"""The identity behind a rewrite, checked with sympy on the rewrite's domain.

Three methods, tried in order; the first that decides is recorded:

1. `sympy`: `simplify(expand_trig(naive - rewrite)) == 0` with real symbols. sympy knows
   `sin(acos(x)) = sqrt(1 - x**2)` and the double-angle formulas, which covers most forms.
2. `sympy, x = cos(2 atan s)`: half angles of acos/asin are beyond sympy's rules, since
   `sqrt(sin(t)**2)` needs the sign of `sin(t)`. On [-1, 1] the substitution
   x = (1 - s²)/(1 + s²), s ≥ 0 (so acos(x) = 2·atan(s), asin(x) = π/2 - 2·atan(s)) makes
   every square root one of a square of a positive quantity, which sympy then takes.
   It covers (-1, 1]; x = -1 is s → ∞, checked as a limit.
3. `points`: exact arithmetic at many rational points of the domain (sympy evaluates
   `sin(acos(3/5))` to 4/5 and decides radicals exactly). Not a proof: a rule whose rewrite
   lands here must carry the written proof in its docstring (tests/test_verify_identity.py
   checks that it says "Proof").
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import sympy

from .expressions import Expression, SympyBackend
from .sampling import PLANE, REAL, UNIT


@dataclass(frozen=True)
class Proof:
    holds: bool
    method: str  # "sympy", "sympy, x = cos(2 atan s)", "points", or "" when it does not hold
    detail: str = ""  # the non-zero residue, or the failing point


_X = sympy.Symbol("x", real=True)
_Y = sympy.Symbol("y", real=True)
_S = sympy.Symbol("s", positive=True)


def _sides(naive: Expression, rewrite: Expression, values: dict) -> list:
    backend = SympyBackend()
    a, b = naive.evaluate(backend, values), rewrite.evaluate(backend, values)
    pairs = list(zip(a, b)) if isinstance(a, tuple) else [(a, b)]
    return [p - q for p, q in pairs]


def _zero(residue) -> bool:
    return sympy.simplify(sympy.expand_trig(residue)) == 0


def prove(naive: Expression, rewrite: Expression, domain: str) -> Proof:
    values = {"x": _X, "y": _Y}
    residues = _sides(naive, rewrite, values)
    if all(_zero(r) for r in residues):
        return Proof(True, "sympy")
    if domain == UNIT:
        substituted = _weierstrass(naive, rewrite)
        if substituted is not None:
            return substituted
    return _points(naive, rewrite, domain, residues)


def _weierstrass(naive: Expression, rewrite: Expression) -> Proof | None:
    x = (1 - _S**2) / (1 + _S**2)
    theta = 2 * sympy.atan(_S)

    class Substituted(SympyBackend):
        def function(self, name: str):
            if name == "acos":
                return lambda v: theta if sympy.simplify(v - x) == 0 else sympy.acos(v)
            if name == "asin":
                return lambda v: sympy.pi / 2 - theta if sympy.simplify(v - x) == 0 else sympy.asin(v)
            return super().function(name)

    backend = Substituted()
    a, b = naive.evaluate(backend, {"x": x}), rewrite.evaluate(backend, {"x": x})
    residue = a - b
    if any(f in residue.atoms(sympy.Function) for f in (sympy.acos, sympy.asin)):
        return None
    if not _zero(residue):
        return None
    # s → ∞ is x = -1, the one point of [-1, 1] the substitution does not reach.
    at_minus_one = sympy.simplify(naive.evaluate(SympyBackend(), {"x": sympy.Integer(-1)})
                                  - rewrite.evaluate(SympyBackend(), {"x": sympy.Integer(-1)}))
    if at_minus_one != 0:
        return Proof(False, "", f"differs at x = -1 by {at_minus_one}")
    return Proof(True, "sympy, x = cos(2 atan s)")


def _rational_points(domain: str, count: int = 40) -> list[dict]:
    fractions = [Fraction(k, count) for k in range(-count, count + 1)]
    if domain == UNIT:
        return [{"x": sympy.Rational(f.numerator, f.denominator)} for f in fractions]
    if domain == REAL:
        return [{"x": sympy.Rational(f.numerator * 7, f.denominator)} for f in fractions if f not in (1, -1)]
    if domain == PLANE:
        return [{"x": sympy.Rational(a.numerator, a.denominator), "y": sympy.Rational(b.numerator, b.denominator)}
                for a, b in zip(fractions, reversed(fractions)) if a or b]
    raise ValueError(domain)


def _points(naive: Expression, rewrite: Expression, domain: str, residues: list) -> Proof:
    for point in _rational_points(domain):
        for residue in residues:
            value = residue.subs({_X: point["x"], _Y: point.get("y", 0)})
            if value.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
                continue  # a pole of both sides
            if sympy.nsimplify(sympy.simplify(value)) != 0:
                return Proof(False, "", f"differs at {point}: {value}")
    return Proof(True, "points")
