"""Values that come back from a run, and how two runs are compared.

Every backend (native executables, shaders on llvmpipe) returns, per function, a list of
columns: one per scalar component of what the function gave back (its result, the vector's
components, what it wrote through a pointer, the numbers it printed). A column knows the
machine epsilon of the type it came from, so float, double and long double results are each
measured in their own units.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

EPS = {
    "float": 2.0**-23,
    "double": 2.0**-52,
    "long double": float(np.finfo(np.longdouble).eps),
}


@dataclass
class Column:
    values: np.ndarray  # one per input point, np.longdouble (exact for every source type)
    eps: float  # machine epsilon of the type the value had
    # Absolute difference forgiven before measuring: a printed "%f" value can flip its last
    # digit on a last-bit change, so one unit of the printed resolution is not an error.
    slack: float = 0.0
    # The original's own rounding noise per point (absolute), where it could be measured:
    # how far its result moves when the same code runs with the other IEEE rounding modes.
    # Near a pole an angle's last bit is worth many digits of the result; a rewrite that
    # removed the angle cannot be expected to agree more closely than the original with itself.
    noise: np.ndarray | None = None


@dataclass
class Agreement:
    """Before (a) against after (b) over all points of one function."""

    points: int = 0  # points whose every component of a was finite
    nan_skipped: int = 0  # points with some component of a NaN or infinite (not compared)
    poles: int = 0  # components where a and b were both beyond the pole threshold
    allowed_nan: int = 0  # components where b is NaN at a documented singularity
    within_noise: int = 0  # components past the bound only by less than the original's noise
    max_error_eps: float = 0.0  # the measure that decides (see compare)
    max_plain_eps: float = 0.0  # |a - b| / (eps * max(1, |a|)), after noise: for the record
    worst_point: int = -1
    worst_column: int = -1
    worst_a: list[str] = field(default_factory=list)
    worst_b: list[str] = field(default_factory=list)
    mismatched_shape: str = ""  # a and b gave different numbers of components


def _show(column: Column, point: int) -> str:
    """A value exactly: float and double in Python's shortest repr, long double in numpy's."""
    value = column.values[point]
    return repr(float(value)) if column.eps >= EPS["double"] else str(value)


NOISE_FACTOR = 2.0  # the spread over rounding modes estimates one rounding flip; allow two


def compare(
    a: list[Column], b: list[Column], bound: float = np.inf, pole: float | None = None,
    allow_nan: np.ndarray | None = None, input_scale: np.ndarray | None = None,
) -> Agreement:  # fmt: skip
    """The error of b against a, in eps of each component's type, relative to max(1, |a|).

    Where a is NaN or infinite the original had no finite answer to keep (the catalog lets a
    rewrite return a number where the original gave NaN); where |a| and |b| both exceed 1/eps
    (or `pole`, when given), both are "at the pole" (tan of a rounded pi/2 is finite, the
    rewrite may be inf): those agree whatever their signs, since which side of pi/2 the
    original's angle rounded to decides its sign. Where a column carries the original's noise,
    twice that is forgiven first; `bound` only decides what is counted as within_noise.
    A finite a that became NaN is the worst error, except at the points `allow_nan` marks
    (a singularity the catalog documents), where it is counted as allowed_nan.

    Two measures come back. max_plain_eps is exactly |a - b| / (eps * max(1, |a|)). The one
    that decides, max_error_eps, also scales by what the original's angle can be worth: an
    angle carries an absolute rounding error of about eps, and the original's result is a
    function of it — through tan near pi/2 its error grows like a^2 (d tan/d theta = 1 + tan^2),
    times an outer factor like r in r*cos(atan2(y, x)) it grows like |r|. So the scale is
    eps * max(1, |a|, a^2, max |input|) (`input_scale` is the per-point max |input|). Where a
    and b differ by more than that, it is not the original's rounding.
    """
    result = Agreement()
    if len(a) != len(b) or any(len(x.values) != len(y.values) for x, y in zip(a, b)):
        result.mismatched_shape = f"before gave {len(a)} components, after {len(b)}"
        return result
    if not a:
        return result
    count = len(a[0].values)
    nonfinite = np.zeros(count, dtype=bool)
    errors = np.zeros((count, len(a)), dtype=np.float64)
    for j, (col_a, col_b) in enumerate(zip(a, b)):
        va = col_a.values.astype(np.longdouble)
        vb = col_b.values.astype(np.longdouble)
        bad = ~np.isfinite(va)
        nonfinite |= bad
        big = np.longdouble(pole if pole is not None else 1 / col_a.eps)
        at_pole = (np.abs(va) > big) & (np.abs(vb) > big)
        result.poles += int(np.count_nonzero(at_pole & ~bad))
        plain_scale = np.longdouble(col_a.eps) * np.maximum(1, np.abs(va))
        with np.errstate(over="ignore", invalid="ignore"):
            conditioned = np.maximum(np.maximum(1, np.abs(va)), va * va)
        if input_scale is not None:
            conditioned = np.maximum(conditioned, input_scale.astype(np.longdouble))
        scale = np.longdouble(col_a.eps) * conditioned
        noise = np.zeros_like(va) if col_a.noise is None else NOISE_FACTOR * col_a.noise.astype(np.longdouble)
        with np.errstate(invalid="ignore", over="ignore"):
            plain = np.maximum(np.abs(va - vb) - np.longdouble(col_a.slack), 0)
            diff = np.where(np.isinf(noise), 0, np.maximum(plain - noise, 0))
            err = diff / scale
            plain_err = np.where(bad | at_pole | np.isnan(vb), 0, diff / plain_scale)
            result.within_noise += int(np.count_nonzero((plain / scale > bound) & (err <= bound) & ~bad & ~at_pole))
        became_nan = np.isnan(vb) & ~bad
        if allow_nan is not None:
            result.allowed_nan += int(np.count_nonzero(became_nan & allow_nan))
            became_nan &= ~allow_nan
            err = np.where(allow_nan & np.isnan(vb), 0, err)
        err = np.where(became_nan, np.inf, err)  # a number became NaN: worst possible
        err = np.where(bad | at_pole, 0, err)
        errors[:, j] = err.astype(np.float64)
        result.max_plain_eps = max(result.max_plain_eps, float(np.max(plain_err)) if len(plain_err) else 0.0)
    result.points = int(np.count_nonzero(~nonfinite))
    result.nan_skipped = int(np.count_nonzero(nonfinite))
    flat = int(np.argmax(errors))
    point, column = divmod(flat, len(a))
    result.max_error_eps = float(errors[point, column])
    if result.max_error_eps > 0:
        result.worst_point, result.worst_column = point, column
        result.worst_a = [_show(c, point) for c in a]
        result.worst_b = [_show(c, point) for c in b]
    return result
