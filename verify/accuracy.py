"""Error of the naive form and of the rewrite, in ulps, against a 60-digit ground truth.

For each input the truth is the naive expression evaluated by mpmath at `DIGITS` significant
digits on the input exactly as the float holds it; the naive form and the rewrite are then
evaluated by numpy in float32 or float64, each operation rounded to that precision. A scalar
error is |computed - truth| in ulps of the truth (the spacing of floats at |truth|); a vector
error is the largest component error in units of eps (absolute, as for a unit direction).

Points whose truth is not representable (a pole: `tan(acos(0))` is 1/0) are excluded and
counted. Points whose truth is exactly zero (`sin(acos(-1))`) have no ulp to count in: there
the error is reported apart, as an absolute error in units of eps (`zeros`). A zero is told
from a tiny value by evaluating again at twice the digits: a true zero shrinks with them. Anything non-finite computed where the truth is finite counts as an infinite error:
a rewrite that returns NaN inside its domain fails loudly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import mpmath
import numpy as np

from .expressions import Expression, MpmathBackend, NumpyBackend, eps
from .sampling import sample

DIGITS = 60


@dataclass(frozen=True)
class ErrorStats:
    max: float
    mean: float
    worst: dict[str, float]  # the input where `max` is reached
    zeros_max: float = 0.0  # absolute error / eps where the truth is exactly 0

    def as_json(self) -> dict:
        out = {"max": _round(self.max), "mean": _round(self.mean), "worst": self.worst}
        if self.zeros_max:
            out["at_zeros_eps"] = _round(self.zeros_max)
        return out


@dataclass(frozen=True)
class Accuracy:
    precision: str  # "float32" or "float64"
    unit: str  # "ulp" for scalars, "eps" for vectors
    samples: int
    excluded: int
    zeros: int  # inputs where the truth is exactly 0 (not in max/mean)
    naive: ErrorStats
    rewrites: tuple[ErrorStats, ...]  # one per template, in the order given

    def as_json(self, index: int) -> dict:
        return {"unit": self.unit, "samples": self.samples, "excluded": self.excluded, "zeros": self.zeros,
                "naive": self.naive.as_json(), "rewrite": self.rewrites[index].as_json()}


def _round(value: float) -> float | str:
    if not np.isfinite(value):
        return "inf"
    if value < 1e-6:
        return 0.0  # exact: what is left is the truth's own last digits
    return float(f"{value:.3g}")


PRECISIONS = {"float32": np.float32, "float64": np.float64}


def truth(naive: Expression, inputs: dict[str, np.ndarray]) -> list:
    """The naive expression at every input, to DIGITS correct digits; None where undefined.

    mpmath's working precision is absolute for a composition: `cos(acos(1e-300))` at 60
    digits is 1e-300 plus an error near 1e-60. So every point is evaluated twice, at DIGITS
    and at 2·DIGITS, and again with doubled digits until two evaluations agree to DIGITS - 10
    significant digits; a value that keeps shrinking as digits grow is exactly 0."""
    backend = MpmathBackend()
    names = naive.variables
    columns = [inputs[name] for name in names]
    values = []
    for point in zip(*columns):
        values.append(_converged(naive, backend, {name: float(v) for name, v in zip(names, point)}))
    return values


_MAX_DIGITS = 2560


def _at(naive: Expression, backend: MpmathBackend, point: dict[str, float], digits: int):
    with mpmath.workdps(digits):
        try:
            value = naive.evaluate(backend, {name: mpmath.mpf(v) for name, v in point.items()})
        except (ValueError, ZeroDivisionError):
            return None
        return value if isinstance(value, tuple) else (value,)


def _converged(naive: Expression, backend: MpmathBackend, point: dict[str, float]):
    digits = DIGITS
    previous = _at(naive, backend, point, digits)
    while previous is not None:
        current = _at(naive, backend, point, 2 * digits)
        if current is None or any(not isinstance(c, mpmath.mpf) for c in current):
            return current if current is None or len(current) > 1 else current[0]
        with mpmath.workdps(2 * digits):
            tolerance = mpmath.mpf(10) ** (10 - DIGITS)
            agree = all(abs(c - p) <= tolerance * abs(c) for c, p in zip(current, previous))
        if agree:
            return current if len(current) > 1 else current[0]
        digits *= 2
        if digits >= _MAX_DIGITS:
            # Still moving at thousands of digits: the components that shrank are zeros.
            snapped = tuple(mpmath.mpf(0) if abs(c) < abs(p) else c for c, p in zip(current, previous))
            return snapped if len(snapped) > 1 else snapped[0]
        previous = current
    return None


def _split(values: list, vector: bool, dtype: type) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(hi, lo, defined) of the truth as float64 pairs; component-major for vectors."""
    limit = float(np.finfo(dtype).max)
    width = 2 if vector else 1
    hi = np.zeros((width, len(values)))
    lo = np.zeros((width, len(values)))
    defined = np.ones(len(values), dtype=bool)
    for i, value in enumerate(values):
        parts = value if vector else (value,)
        if value is None or any(not isinstance(p, mpmath.mpf) or abs(p) > limit for p in parts):
            defined[i] = False  # complex (outside the domain), undefined, or a pole
            continue
        for c, p in enumerate(parts):
            h = float(p)
            hi[c, i], lo[c, i] = h, float(p - h)
    return hi, lo, defined


def errors(computed, hi: np.ndarray, lo: np.ndarray, vector: bool, dtype: type) -> np.ndarray:
    """Per-point error: ulps of the truth for scalars, absolute/eps (worst component) for vectors
    and where the truth is 0."""
    components = computed if vector else (computed,)
    out = np.zeros(hi.shape[1])
    with np.errstate(all="ignore"):
        for c, value in enumerate(components):
            value = np.broadcast_to(np.asarray(value, dtype=np.float64), hi.shape[1:])
            diff = np.abs((value - hi[c]) - lo[c])
            if vector:
                err = diff / eps(dtype)
            else:
                ulp = np.spacing(np.abs(hi[c]).astype(dtype)).astype(np.float64)
                err = np.where(hi[c] == 0, diff / eps(dtype), diff / ulp)
            err = np.where(np.isfinite(value), err, np.inf)
            out = np.maximum(out, err)
    return out


def _stats(err: np.ndarray, zero: np.ndarray, inputs: dict[str, np.ndarray]) -> ErrorStats:
    counted = np.where(zero, 0.0, err)
    worst = int(np.argmax(counted))
    n = max(1, int((~zero).sum()))
    return ErrorStats(float(counted.max()), float(counted.sum() / n),
                      {name: float(v[worst]) for name, v in inputs.items()},
                      float(err[zero].max()) if zero.any() else 0.0)


def measure(naive: Expression, rewrites: Sequence[Expression], domain: str, precision: str, n: int) -> Accuracy:
    """Errors of `naive` and each of `rewrites` on n sampled inputs of `domain`."""
    dtype = PRECISIONS[precision]
    inputs = sample(domain, dtype, n)
    vector = naive.is_vector
    hi, lo, defined = _split(truth(naive, inputs), vector, dtype)
    kept = {name: v[defined] for name, v in inputs.items()}
    hi, lo = hi[:, defined], lo[:, defined]
    zero = np.zeros(hi.shape[1], dtype=bool) if vector else hi[0] == 0
    backend = NumpyBackend(dtype)

    def stats_of(expression: Expression) -> ErrorStats:
        with np.errstate(all="ignore"):
            computed = expression.evaluate(backend, kept)
        return _stats(errors(computed, hi, lo, vector, dtype), zero, kept)

    return Accuracy(precision, "eps" if vector else "ulp", int(defined.sum()), int((~defined).sum()), int(zero.sum()),
                    stats_of(naive), tuple(stats_of(r) for r in rewrites))


# "At least as accurate", with the rounding every float result carries: a rewrite within one
# ulp (max) and half an ulp (mean) is correctly rounded or nearly, whatever the naive form did.
ROUNDING_MAX, ROUNDING_MEAN = 1.0, 0.5


def at_least_as_accurate(naive: ErrorStats, rewrite: ErrorStats) -> bool:
    return rewrite.max <= max(naive.max, ROUNDING_MAX) and rewrite.mean <= max(naive.mean, ROUNDING_MEAN)
