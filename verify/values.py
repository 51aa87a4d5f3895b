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


@dataclass
class Agreement:
    """Before (a) against after (b) over all points of one function."""

    points: int = 0  # points whose every component of a was finite
    nan_skipped: int = 0  # points with some component of a NaN or infinite (not compared)
    poles: int = 0  # components where a and b were both beyond the pole threshold
    allowed_nan: int = 0  # components where b is NaN at a documented singularity
    closer: int = 0  # components past the bound where b was no farther from the reference than a
    max_error_eps: float = 0.0  # the measure that decides (see compare)
    max_plain_eps: float = 0.0  # |a - b| / (eps * max(1, |a|)) at compared points: for the record
    worst_point: int = -1
    worst_column: int = -1
    worst_a: list[str] = field(default_factory=list)
    worst_b: list[str] = field(default_factory=list)
    mismatched_shape: str = ""  # a and b gave different numbers of components


REFERENCE_SLACK = 2.0**-8
REFERENCE_ULPS = 4.0


def _angle_scale(va: np.ndarray, vb: np.ndarray, inputs: np.ndarray | None) -> np.ndarray:
    """max(1, |a|, a^2, b^2, |input|): what an absolute angle error of one eps can become.
    b counts too: next to a pole an inaccurate original can land far from it (llvmpipe's
    tan(2*atan(x)) is -179 where the exact value, and the rewrite, are -4.4e6)."""
    with np.errstate(over="ignore", invalid="ignore"):
        wider = np.where(np.isfinite(vb), vb * vb, 0)
        scale = np.maximum(np.maximum(np.maximum(1, np.abs(va)), va * va), wider)
    return scale if inputs is None else np.maximum(scale, inputs.astype(np.longdouble))


def _show(column: Column, point: int) -> str:
    """A value exactly: float and double in Python's shortest repr, long double in numpy's."""
    value = column.values[point]
    return repr(float(value)) if column.eps >= EPS["double"] else str(value)


def compare(
    a: list[Column], b: list[Column], bound: float = np.inf, pole: float | None = None,
    allow_nan: np.ndarray | None = None, reference: list[Column] | None = None,
    angle_scale: np.ndarray | None = None,
) -> Agreement:  # fmt: skip
    """The error of b against a, in eps of each component's type, relative to max(1, |a|).

    Where a is NaN or infinite the original had no finite answer to keep (the catalog lets a
    rewrite return a number where the original gave NaN). Where |a| and |b| both exceed 1/eps
    (or `pole`), both are at the pole (tan of a rounded pi/2 is finite, the rewrite may be
    inf): they agree whatever their signs, since which side of pi/2 the original's angle
    rounded to decides its sign. A finite a that became NaN is the worst error, except at
    the points `allow_nan` marks (a singularity the catalog documents).

    An original that goes through an angle can be far from exact by itself (near tan's pole
    the angle's last bit is worth many digits of the result), and a rewrite without the angle
    cannot agree with it more closely than it is right. So, given a `reference` (the original
    evaluated in a wider type), a point past `bound` still counts as agreeing by how much b is
    farther from the reference than a is: the catalog's "at least as accurate". Where there is
    no wider reference (long double natively; everything on llvmpipe, where no wider type has
    trig functions), `angle_scale` (per point, the largest |input|) widens the scale to
    eps * max(1, |a|, a^2, b^2, |input|): an absolute angle error of eps becomes a^2 through
    tan and |r| through an outer factor r.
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
        eps = np.longdouble(col_a.eps)
        with np.errstate(invalid="ignore", over="ignore"):
            diff = np.maximum(np.abs(va - vb) - np.longdouble(col_a.slack), 0)
            plain = diff / (eps * np.maximum(1, np.abs(va)))
            err = plain
            # The long double reference is wider than float and double only.
            if reference is not None and col_a.slack == 0 and col_a.eps >= EPS["double"]:
                vw = reference[j].values.astype(np.longdouble)
                # The reference has an error of its own: about 2^-11 of the original's (11
                # more bits through the same steps; 2^-8 of |a - w| leaves room for that), and
                # at least its own rounding amplified as the original's is (the scale below).
                off = np.abs(va - vw)
                own = REFERENCE_ULPS * EPS["long double"] * _angle_scale(va, vb, angle_scale)
                excess = np.maximum(np.abs(vb - vw) - off * (1 + REFERENCE_SLACK) - own, 0)
                excess = excess / (eps * np.maximum(1, np.abs(va)))
                usable = np.isfinite(excess)
                result.closer += int(np.count_nonzero(usable & (err > bound) & (excess <= bound) & ~bad & ~at_pole))
                err = np.where(usable, np.minimum(err, excess), err)
            elif angle_scale is not None:
                err = diff / (eps * _angle_scale(va, vb, angle_scale))
        became_nan = np.isnan(vb) & ~bad
        if allow_nan is not None:
            result.allowed_nan += int(np.count_nonzero(became_nan & allow_nan))
            err = np.where(became_nan & allow_nan, 0, err)
            became_nan &= ~allow_nan
        err = np.where(became_nan, np.inf, err)  # a number became NaN: worst possible
        err = np.where(bad | at_pole, 0, err)
        plain = np.where(bad | at_pole | np.isnan(vb), 0, plain)
        result.max_plain_eps = max(result.max_plain_eps, float(np.max(plain)))
        errors[:, j] = err.astype(np.float64)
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
