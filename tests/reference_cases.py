"""Inputs for the reference library and the checks every language's results must pass.

One point is 14 numbers: a[3], b[3] (unit 3D vectors), la, lb (lengths for the general
quaternion: it gets la*a and lb*b), p[2] (a unit 2D vector), q[2] (a 2D vector), r[2] (a 2D
vector of any length, 1e-30 to 1e30, or exactly (0, 0), for the snaps). Every language runs all
eight functions on each point and returns 36 numbers:

    0-8    rotation_align(a, b), row by row
    9-12   quat_from_to_unit(a, b), (w, x, y, z)
    13-16  quat_from_to(la*a, lb*b), (w, x, y, z)
    17-25  basis_from_direction(a), the matrix with columns t, b, n, row by row
    26     angle_between(a, b)
    27-30  rotation_from_direction(p), row by row
    31     angle_between(p, q)
    32-33  snap4(r)
    34-35  snap8(r)

The checks run in long double on the inputs as the language saw them (rounded to its float
type) and return the worst error of each property in eps of that type, so a test can assert a
bound and print the figure.
"""

from __future__ import annotations

import numpy as np

IN, OUT = 14, 36
LD = np.longdouble


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _turned(a: np.ndarray, angle: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """a turned by `angle` about a random axis orthogonal to a."""
    axis = _unit(np.cross(a, rng.normal(size=a.shape)))
    return _unit(a * np.cos(angle)[:, None] + np.cross(axis, a) * np.sin(angle)[:, None])


def points(count: int, seed: int = 4) -> np.ndarray:
    """`count` points per family: random, near parallel, near anti-parallel, exactly parallel,
    exactly anti-parallel, and along / near the axes (the basis's n = ±z and its neighbours)."""
    rng = np.random.default_rng(seed)
    a = _unit(rng.normal(size=(count, 3)))
    tiny = 10.0 ** rng.uniform(-9, -1, count)
    axes = np.array([[0, 0, 1], [0, 0, -1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], dtype=float)
    along = axes[rng.integers(0, 6, count)]
    near_axis = _unit(along + rng.normal(size=(count, 3)) * 10.0 ** rng.uniform(-9, -2, count)[:, None])
    families = [
        (a, _unit(rng.normal(size=(count, 3)))),
        (a, _turned(a, tiny, rng)),
        (a, -_turned(a, tiny, rng)),
        (a, a.copy()),
        (a, -a),
        (along, -along),
        (near_axis, -_turned(near_axis, tiny, rng)),
        (near_axis, _turned(near_axis, tiny, rng)),
    ]
    first = np.concatenate([f[0] for f in families])
    second = np.concatenate([f[1] for f in families])
    n = first.shape[0]
    lengths = 10.0 ** rng.uniform(-3, 3, (n, 2))
    # 2D: random angles, and angles within 1e-13 to 1e-6 rad of every multiple of pi/8 (snap
    # ties, for float and for double).
    phi = rng.uniform(-np.pi, np.pi, n)
    ties = n // 4
    phi[:ties] = rng.integers(-8, 8, ties) * np.pi / 8 + rng.normal(size=ties) * 10.0 ** rng.uniform(-13, -6, ties)
    p = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    turn = phi + 10.0 ** rng.uniform(-9, 0, n)
    q = np.stack([np.cos(turn), np.sin(turn)], axis=1)
    q[: n // 2] *= -1  # half near anti-parallel to p
    q *= 10.0 ** rng.uniform(-2, 2, (n, 1))
    # The snaps' input: p at lengths 10^U(-30, 30) (every 8th unit, every 16th exactly (+0, +0)).
    r = p * 10.0 ** rng.uniform(-30, 30, (n, 1))
    r[::8] = p[::8]
    r[::16] = 0.0
    return np.concatenate([first, second, lengths, p, q, r], axis=1)


def rounded(inputs: np.ndarray, dtype: type) -> np.ndarray:
    """The inputs as a program with float type `dtype` sees them, in long double."""
    return inputs.astype(dtype).astype(LD)


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """v rotated by the (w, x, y, z) quaternion q (normalized here)."""
    q = q / np.sqrt((q * q).sum(axis=1, keepdims=True))
    w, u = q[:, :1], q[:, 1:]
    t = 2 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _true_quat(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The minimal-arc quaternion from direction a to direction b, stable everywhere but at
    exactly anti-parallel inputs (NaN there)."""
    a, b = _unit(a), _unit(b)
    s = np.cross(a, b)
    c = (a * b).sum(axis=1)
    # (1 + c, s) ~ (|s|^2, (1 - c) s): the second has no cancellation for c < 0.
    direct = np.concatenate([(1 + c)[:, None], s], axis=1)
    flipped = np.concatenate([(s * s).sum(axis=1)[:, None], (1 - c)[:, None] * s], axis=1)
    q = np.where((c >= 0)[:, None], direct, flipped)
    with np.errstate(invalid="ignore", divide="ignore"):
        return q / np.sqrt((q * q).sum(axis=1, keepdims=True))


def _snap_truth(r: np.ndarray, step: float, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """(expected snap: the atan2 angle of r, in long double, rounded to a multiple of step; mask
    of the points more than `margin` rad from a tie). r = (+0, +0) expects (1, 0)."""
    phi = np.arctan2(r[:, 1], r[:, 0])
    k = np.round(phi / step)
    expected = np.stack([np.cos(k * step), np.sin(k * step)], axis=1).astype(float)
    frac = np.abs(phi / step - np.floor(phi / step) - 0.5)
    return expected, frac * step > margin


def check(inputs: np.ndarray, outputs: np.ndarray, dtype: type) -> dict[str, float]:
    """Worst error of each property, in eps of `dtype` (counts for the snaps)."""
    eps = float(np.finfo(dtype).eps)
    x = rounded(inputs, dtype)
    y = outputs.astype(LD)
    a, b, la, lb, p, q, r = x[:, 0:3], x[:, 3:6], x[:, 6:7], x[:, 7:8], x[:, 8:10], x[:, 10:12], x[:, 12:14]
    R = y[:, 0:9].reshape(-1, 3, 3)
    eye = np.eye(3, dtype=LD)
    c = (a * b).sum(axis=1)
    well = 1 + c > 1e-2  # where the minimal rotation is well conditioned
    found: dict[str, float] = {}

    def worst(name: str, err: np.ndarray, scale: float = eps) -> None:
        err = np.asarray(err, dtype=LD)
        found[name] = float(np.nanmax(err) / scale) if np.all(np.isfinite(err)) else float("inf")

    worst("align_orthogonality", np.abs(np.einsum("nki,nkj->nij", R, R) - eye).max(axis=(1, 2)))
    det = (R[:, 0, 0] * (R[:, 1, 1] * R[:, 2, 2] - R[:, 1, 2] * R[:, 2, 1])
           - R[:, 0, 1] * (R[:, 1, 0] * R[:, 2, 2] - R[:, 1, 2] * R[:, 2, 0])
           + R[:, 0, 2] * (R[:, 1, 0] * R[:, 2, 1] - R[:, 1, 1] * R[:, 2, 0]))
    worst("align_det", np.abs(det - 1))
    worst("align_maps_from_to", np.abs(np.einsum("nij,nj->ni", R, a) - b).max(axis=1))
    qa = _true_quat(a, b)
    true_R = np.stack([_rotate(qa, np.tile(e, (len(a), 1))) for e in eye], axis=2)
    worst("align_is_minimal_rotation", np.abs(R - true_R).max(axis=(1, 2))[well])
    # The general quaternion's inputs are products the language rounds to its own type.
    ua, vb = (a * la).astype(dtype).astype(LD), (b * lb).astype(dtype).astype(LD)
    for key, qq, u, v in (("quat_unit", y[:, 9:13], a, b), ("quat_general", y[:, 13:17], ua, vb)):
        worst(f"{key}_norm", np.abs((qq * qq).sum(axis=1) - 1))
        worst(f"{key}_maps_from_to", np.abs(_rotate(qq, _unit(u)) - _unit(v)).max(axis=1))
        worst(f"{key}_is_minimal", np.abs(qq - _true_quat(u, v)).max(axis=1)[well])
        found[f"{key}_negative_w"] = float((qq[:, 0] < 0).sum())
    B = y[:, 17:26].reshape(-1, 3, 3)
    worst("basis_orthonormality", np.abs(np.einsum("nki,nkj->nij", B, B) - eye).max(axis=(1, 2)))
    worst("basis_right_handed", np.abs(np.cross(B[:, :, 0], B[:, :, 1]) - B[:, :, 2]).max(axis=1))
    worst("basis_third_is_n", np.abs(B[:, :, 2] - a).max(axis=1))
    true_angle = np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), c)
    worst("angle_between_3d", np.abs(y[:, 26] - true_angle))
    d = p / np.sqrt((p * p).sum(axis=1, keepdims=True))
    expected = np.stack([d[:, 0], -d[:, 1], d[:, 1], d[:, 0]], axis=1)
    worst("rotation_from_direction", np.abs(y[:, 27:31] - expected).max(axis=1))
    true_2d = np.arctan2(np.abs(p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0]), (p * q).sum(axis=1))
    worst("angle_between_2d", np.abs(y[:, 31] - true_2d))
    for key, cols, step in (("snap4", slice(32, 34), np.pi / 2), ("snap8", slice(34, 36), np.pi / 4)):
        # Ties excluded: the points within 8 eps rad of one (snap8's boundary test t |x| is
        # within about an ulp of the exact one; atan2's rounding decides the original's).
        want, clear = _snap_truth(r, step, 8 * eps)
        wrong = np.abs(y[:, cols].astype(float) - want).max(axis=1) > 4 * eps
        found[f"{key}_wrong"] = float(wrong[clear].sum())
        found[f"{key}_checked"] = float(clear.sum())
        zero = (r[:, 0] == 0) & (r[:, 1] == 0)
        found[f"{key}_zero_not_x"] = float((~(y[:, cols] == np.array([1, 0])).all(axis=1))[zero].sum())
        found[f"{key}_zero_checked"] = float(zero.sum())
    return found


# The bounds every language must meet, in eps of its float type (snaps: wrong counts).
BOUNDS = {
    # Measured worst cases over these points: 5.4 (f32) and 6.7 (f64) eps, in the c < 0 branch
    # (the rounding of |n|^2 in Rodrigues' term, and inputs that are unit only to rounding).
    "align_orthogonality": 8,
    "align_det": 10,
    "align_maps_from_to": 6,
    "align_is_minimal_rotation": 64,
    "quat_unit_norm": 6,
    "quat_unit_maps_from_to": 6,
    "quat_unit_is_minimal": 64,
    "quat_unit_negative_w": 0,
    "quat_general_norm": 6,
    # Exactly anti-parallel unit vectors scaled to other lengths (and rounded) are anti-parallel
    # only to about eps: u x v is then rounding noise of eps |u| |v|, and so is the axis.
    # Measured 37.4 eps in f32 (4.4e-6), 4.7 in f64; elsewhere within 8.
    "quat_general_maps_from_to": 48,
    "quat_general_is_minimal": 64,
    "quat_general_negative_w": 0,
    "basis_orthonormality": 6,
    "basis_right_handed": 6,
    "basis_third_is_n": 0,
    "angle_between_3d": 6,
    "rotation_from_direction": 4,
    "angle_between_2d": 6,
    "snap4_wrong": 0,
    "snap8_wrong": 0,
    "snap4_zero_not_x": 0,  # (0, 0) -> (1, 0), as atan2(0, 0) = 0 gives
    "snap8_zero_not_x": 0,
}


def violations(found: dict[str, float], bounds: dict[str, float] | None = None) -> list[str]:
    limits = {**BOUNDS, **(bounds or {})}
    return [f"{k}: {found[k]:.3g} > {v}" for k, v in limits.items() if not found[k] <= v]
