"""Inputs for a rewrite: uniform over its domain plus clusters where formulas break.

A domain is read off the pattern's inverse function: `acos`/`asin` take [-1, 1] (clusters at
±1, where `1 - x*x` cancels, and at 0); `atan` takes the real line (magnitudes from tiny to
the largest whose square is finite — beyond it the atan forms' `x*x` overflows, which is the
stated reason they are unsafe — and a cluster at ±1, the pole of `tan(2*atan(x))`); `atan2`
takes the plane (all directions, magnitudes 1e-15..1e15, a cluster hugging the axes, where
one coordinate is tiny next to the other; never the origin, the stated unsafe point).

Every stratum draws from its own generator with `Generator.random(k)`, whose first k values
do not depend on how many are drawn later: a smaller sample (CI) is a subset of the full one,
so the figures it measures can only be at most the recorded ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .expressions import Expression, eps, largest_safe_square

UNIT, REAL, PLANE = "unit", "real", "plane"


@dataclass(frozen=True)
class Stratum:
    name: str
    fraction: float
    draw: Callable[[np.random.Generator, int, type], dict[str, np.ndarray]]


def domain_of(pattern: Expression) -> str:
    functions = pattern.functions()
    if "atan2" in functions:
        return PLANE
    if functions & {"acos", "asin"}:
        return UNIT
    if "atan" in functions:
        return REAL
    raise ValueError(f"no inverse trig function in {pattern.source!r}: which domain?")


def sample(domain: str, dtype: type, n: int, seed: int = 20261213) -> dict[str, np.ndarray]:
    """n inputs (plus a few exact special points) for `domain`, as arrays of `dtype`."""
    strata = _STRATA[domain]
    parts: list[dict[str, np.ndarray]] = [_specials(domain, dtype)]
    for index, stratum in enumerate(strata):
        k = max(1, round(n * stratum.fraction))
        rng = np.random.default_rng([seed, index, np.finfo(dtype).bits])
        parts.append(stratum.draw(rng, k, dtype))
    names = parts[0].keys()
    return {name: np.concatenate([p[name] for p in parts]).astype(dtype) for name in names}


def _log_uniform(u: np.ndarray, lo: float, hi: float) -> np.ndarray:
    return np.exp(math.log(lo) + u * (math.log(hi) - math.log(lo)))


def _sign(u: np.ndarray) -> np.ndarray:
    return np.where(u < 0.5, -1.0, 1.0)


def _tiny(dtype: type) -> float:
    return float(np.finfo(dtype).tiny) * 10


def _unit_uniform(rng: np.random.Generator, k: int, dtype: type) -> dict[str, np.ndarray]:
    return {"x": 2 * rng.random(k) - 1}


def _unit_near_one(rng: np.random.Generator, k: int, dtype: type) -> dict[str, np.ndarray]:
    u = rng.random((k, 2)).T
    return {"x": _sign(u[0]) * (1 - _log_uniform(u[1], eps(dtype) / 2, 0.1))}


def _near_zero(rng: np.random.Generator, k: int, dtype: type) -> dict[str, np.ndarray]:
    u = rng.random((k, 2)).T
    return {"x": _sign(u[0]) * _log_uniform(u[1], _tiny(dtype), 0.1)}


def _real_magnitudes(rng: np.random.Generator, k: int, dtype: type) -> dict[str, np.ndarray]:
    u = rng.random((k, 2)).T
    return {"x": _sign(u[0]) * _log_uniform(u[1], _tiny(dtype), largest_safe_square(dtype) / 2)}


def _real_uniform(rng: np.random.Generator, k: int, dtype: type) -> dict[str, np.ndarray]:
    return {"x": 8 * rng.random(k) - 4}


def _real_near_one(rng: np.random.Generator, k: int, dtype: type) -> dict[str, np.ndarray]:
    u = rng.random((k, 3)).T
    offset = _sign(u[1]) * _log_uniform(u[2], eps(dtype), 0.1)
    return {"x": _sign(u[0]) * (1 + offset)}


def _polar(angle: np.ndarray, radius: np.ndarray) -> dict[str, np.ndarray]:
    return {"y": radius * np.sin(angle), "x": radius * np.cos(angle)}


def _plane_directions(rng: np.random.Generator, k: int, dtype: type) -> dict[str, np.ndarray]:
    u = rng.random((k, 2)).T
    return _polar(math.pi * (2 * u[0] - 1), _log_uniform(u[1], 1e-15, 1e15))


def _plane_near_axes(rng: np.random.Generator, k: int, dtype: type) -> dict[str, np.ndarray]:
    u = rng.random((k, 4)).T
    axis = np.floor(4 * u[0]) * (math.pi / 2)
    offset = _sign(u[1]) * _log_uniform(u[2], 1e-8, 0.1)
    return _polar(axis + offset, _log_uniform(u[3], 1e-3, 1e3))


def _plane_box(rng: np.random.Generator, k: int, dtype: type) -> dict[str, np.ndarray]:
    u = rng.random((k, 2)).T
    y, x = 2 * u[0] - 1, 2 * u[1] - 1
    keep = (x != 0) | (y != 0)
    return {"y": y[keep], "x": x[keep]}


def _specials(domain: str, dtype: type) -> dict[str, np.ndarray]:
    e = eps(dtype)
    if domain == UNIT:
        points = [-1, -0.5, 0, 0.5, 1, 1 - e / 2, -(1 - e / 2), 1 - e, -(1 - e), math.sqrt(0.5), -math.sqrt(0.5)]
        return {"x": np.array(points, dtype=np.float64)}
    if domain == REAL:
        return {"x": np.array([0, 1, -1, 0.5, -0.5, 2, -2, 1e4, -1e4], dtype=np.float64)}
    pairs = [(0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (-1, 1), (1e-10, 1), (1, 1e-10)]
    return {"y": np.array([p[0] for p in pairs], float), "x": np.array([p[1] for p in pairs], float)}


_STRATA: dict[str, tuple[Stratum, ...]] = {
    UNIT: (Stratum("uniform [-1, 1]", 0.5, _unit_uniform), Stratum("near ±1", 0.3, _unit_near_one),
           Stratum("near 0", 0.2, _near_zero)),
    REAL: (Stratum("magnitudes tiny..1e19/1e154", 0.5, _real_magnitudes), Stratum("uniform [-4, 4]", 0.25, _real_uniform),
           Stratum("near ±1", 0.25, _real_near_one)),
    PLANE: (Stratum("all directions, |v| 1e-15..1e15", 0.5, _plane_directions),
            Stratum("near the axes", 0.3, _plane_near_axes), Stratum("box [-1, 1]²", 0.2, _plane_box)),
}


def describe(domain: str) -> str:
    return ", ".join(f"{s.name} {round(s.fraction * 100)}%" for s in _STRATA[domain])
