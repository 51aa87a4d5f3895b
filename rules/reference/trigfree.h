/* trigfree.h - rotations, quaternions, bases, angles and snaps built from dot and cross
   products, without trigonometry. Header-only, C99 and C++17, tied to no vector library.
   Shipped with notrig (`notrig reference --lang c` prints it); MIT licence.

   C: functions prefixed trigfree_ on float arrays, and the same with the suffix _d on double
   arrays. Matrices are row-major arrays (out[3*i + j] is row i, column j) of the matrix that
   multiplies column vectors (R * v). Quaternions are (w, x, y, z) with w the scalar part.

   C++ (namespace trigfree): generic templates over any vector type with .x .y (.z) members;
   the result type is the caller's and is brace-initialized from scalars:
     rotation_align_rows<M>(from, to)     M{r00, r01, r02, r10, ...}  (nine scalars, row by row)
     rotation_align_cols<M>(from, to)     M{r00, r10, r20, r01, ...}  (column by column)
     quat_from_to_wxyz<Q>(u, v) / quat_from_to_xyzw<Q>(u, v), and the _unit variants
     quat_from_to_unit_wxyz<Q> / quat_from_to_unit_xyzw<Q> for unit inputs
     rotation_from_direction_rows<M2>(d) / rotation_from_direction_cols<M2>(d)
     basis_from_direction_rows<M>(n) / basis_from_direction_cols<M>(n) (columns t, b, n),
     basis_from_direction(n, t, b)
     angle_between(a, b) (2D or 3D), snap4(v), snap8(v) (same vector type back)
   Include glm (GLM_VERSION) or Eigen (EIGEN_WORLD_VERSION) BEFORE this header to also get
   overloads that take and return their types: rotation_align(a, b) -> glm::mat3 / dmat3 or
   Eigen::Matrix3f / 3d, quat_from_to(a, b) and quat_from_to_unit(a, b) -> glm::quat / dquat or
   Eigen::Quaternionf / d, rotation_from_direction(d) -> glm::mat2 / Eigen::Matrix2f,
   basis_from_direction(n) -> glm::mat3 / Eigen::Matrix3f, and for Eigen also angle_between,
   snap4 and snap8 on Eigen::Vector2f/3f (2d/3d). Including this header again after glm or
   Eigen adds their overloads.

   Preconditions, per function: rotation_align, quat_from_to_unit and basis_from_direction
   need unit vectors (normalize first: the result is wrong, not NaN, otherwise);
   quat_from_to, rotation_from_direction, angle_between, snap4 and snap8 take any length. Behaviour at
   the degenerate inputs is documented on each function below. */

#ifndef TRIGFREE_H
#define TRIGFREE_H

#include <math.h>

#if defined(__CUDACC__)
#define TRIGFREE_FN static inline __host__ __device__
#else
#define TRIGFREE_FN static inline
#endif

/* BEGIN GENERATED CORE: scripts/gen-reference writes float and double from scripts/trigfree_core.h.in */
/* ---- float ------------------------------------------------------------------------------ */

/* A unit vector orthogonal to the unit vector n: the first column of
   trigfree_basis_from_direction (n.z >= 0 and n.z < 0 use two different formulas). */
TRIGFREE_FN void trigfree_detail_perpendicular(const float n[3], float out[3])
{
    const float s = n[2] >= 0.0f ? 1.0f : -1.0f;
    const float a = -1.0f / (s + n[2]);
    const float b = n[0] * n[1] * a;
    out[0] = 1.0f + s * n[0] * n[0] * a;
    out[1] = s * b;
    out[2] = -s * n[0];
}

/* Orthonormal right-handed basis (t, b, n) around the unit vector n, from the formula of
   Duff et al. 2017 ("Building an orthonormal basis, revisited"). Continuous everywhere except
   across the plane n.z = 0, where the sign s of n.z flips (the basis turns there). */
TRIGFREE_FN void trigfree_basis_from_direction(const float n[3], float t[3], float b[3])
{
    const float s = n[2] >= 0.0f ? 1.0f : -1.0f;
    const float a = -1.0f / (s + n[2]);
    const float k = n[0] * n[1] * a;
    t[0] = 1.0f + s * n[0] * n[0] * a;
    t[1] = s * k;
    t[2] = -s * n[0];
    b[0] = k;
    b[1] = s + n[1] * n[1] * a;
    b[2] = -n[1];
}

/* The rotation R with R*from = to for unit vectors, row-major in out[9] (out[3*i + j] is row i,
   column j; R acts on column vectors). v = from x to, c = from . to, n = v made orthogonal to
   from (v's rounding error is not; n = v in exact arithmetic):
     c >= 0: R = c I + [v]x + n n^T / (1 + c)         (the direct formula: 1 + c >= 1)
     c <  0: R = c I + [v]x + n n^T (1 - c) / |n|^2   (Rodrigues' formula with the axis n / |n|)
   The two are the same matrix (|v|^2 = (1 - c)(1 + c)), the minimal rotation about from x to, so
   R is continuous across c = 0; the second never divides by 1 + c, and stays a proper rotation
   (det +1, R^T R = I: within 10 eps measured, float and double) up to exactly anti-parallel
   inputs. There (|n|^2 <=
   1e-30, where n is rounding noise) R is the half turn 2 p p^T - I about a unit p orthogonal to
   from. One division, selected without a branch: a branch on the sign of c mispredicts half the
   time on random directions. */
TRIGFREE_FN void trigfree_rotation_align(const float from[3], const float to[3], float out[9])
{
    const float vx = from[1] * to[2] - from[2] * to[1];
    const float vy = from[2] * to[0] - from[0] * to[2];
    const float vz = from[0] * to[1] - from[1] * to[0];
    const float c = from[0] * to[0] + from[1] * to[1] + from[2] * to[2];
    const float d = vx * from[0] + vy * from[1] + vz * from[2];
    /* 1 for c >= +0, else 0: the select as arithmetic (exact), which compilers keep branch-free.
       At c = -0 either formula is right. */
    const float up = 0.5f + 0.5f * copysignf(1.0f, c);
    float n[3], nn, den, k;
    n[0] = vx - d * from[0];
    n[1] = vy - d * from[1];
    n[2] = vz - d * from[2];
    nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    den = up * (1.0f + c) + (1.0f - up) * nn; /* 1 + c >= 1 when c >= 0, |n|^2 otherwise */
    k = (1.0f - (1.0f - up) * c) / den;
    if (!(den > 1e-30f)) {
        trigfree_detail_perpendicular(from, n);
        k = 1.0f - c;
    }
    out[0] = n[0] * n[0] * k + c;
    out[1] = n[0] * n[1] * k - vz;
    out[2] = n[0] * n[2] * k + vy;
    out[3] = n[1] * n[0] * k + vz;
    out[4] = n[1] * n[1] * k + c;
    out[5] = n[1] * n[2] * k - vx;
    out[6] = n[2] * n[0] * k - vy;
    out[7] = n[2] * n[1] * k + vx;
    out[8] = n[2] * n[2] * k + c;
}

/* Shared by both quaternion functions: m = |u||v| (1 for unit inputs), s = u x v, c = u . v.
   n = s made orthogonal to u (n = s in exact arithmetic; s's rounding error is not orthogonal).
   c >= 0: q = (m + c, n), normalized.
   c <  0: q = (|n|^2 / (m - c), n), normalized. The same quaternion
   (|s|^2 = (m - c)(m + c)) without the cancellation in m + c: the half turn about n composed
   with the direct quaternion of -u onto v. Exactly anti-parallel (|n|^2 <= 1e-30 m^2, i.e. an
   angle within 1e-15 of pi, where n is rounding noise): the half turn (0, p) about a unit p
   orthogonal to u. mm = m * m = |u|^2 |v|^2. */
TRIGFREE_FN void trigfree_detail_quat(const float u[3], const float v[3], float m, float uu, float mm, float q[4])
{
    const float sx = u[1] * v[2] - u[2] * v[1];
    const float sy = u[2] * v[0] - u[0] * v[2];
    const float sz = u[0] * v[1] - u[1] * v[0];
    const float c = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    /* n: s made orthogonal to u (harmless for c >= 0, where s is accurate anyway) */
    const float d = (sx * u[0] + sy * u[1] + sz * u[2]) / uu;
    const float nx = sx - d * u[0], ny = sy - d * u[1], nz = sz - d * u[2];
    const float nn = nx * nx + ny * ny + nz * nz;
    /* 1 for c >= +0, else 0: the two cases selected by arithmetic (exact), no branch to mispredict */
    const float up = 0.5f + 0.5f * copysignf(1.0f, c);
    float inv;
    q[0] = up * (m + c) + (1.0f - up) * (nn / (m - c + up));
    q[1] = nx;
    q[2] = ny;
    q[3] = nz;
    if (!(nn > 1e-30f * mm) && up < 0.5f) {
        const float r = 1.0f / sqrtf(uu);
        const float unit[3] = {u[0] * r, u[1] * r, u[2] * r};
        q[0] = 0.0f;
        trigfree_detail_perpendicular(unit, q + 1);
    }
    inv = 1.0f / sqrtf(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    q[0] *= inv;
    q[1] *= inv;
    q[2] *= inv;
    q[3] *= inv;
}

/* The unit quaternion (w, x, y, z) rotating the unit vector u onto the unit vector v. */
TRIGFREE_FN void trigfree_quat_from_to_unit(const float u[3], const float v[3], float out_wxyz[4])
{
    trigfree_detail_quat(u, v, 1.0f, 1.0f, 1.0f, out_wxyz);
}

/* The unit quaternion (w, x, y, z) rotating the direction of u onto the direction of v, for
   vectors of any non-zero length (in float, |u| |v| within about 1e-15 .. 1e15 so that |u|^2 |v|^2
   neither overflows nor underflows); a zero vector gives NaN. */
TRIGFREE_FN void trigfree_quat_from_to(const float u[3], const float v[3], float out_wxyz[4])
{
    const float uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    const float vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    trigfree_detail_quat(u, v, sqrtf(uu * vv), uu, uu * vv, out_wxyz);
}

/* The 2D rotation whose first column is normalize(d) (the rotation by atan2(d.y, d.x)),
   row-major: out = {x, -y, y, x}. Any length works (d is scaled by its largest component
   first, so tiny and huge vectors neither underflow nor overflow). d = (0, 0) gives the
   identity, the rotation by atan2(0, 0) = 0. */
TRIGFREE_FN void trigfree_rotation_from_direction(const float d[2], float out[4])
{
    const float ax = fabsf(d[0]), ay = fabsf(d[1]);
    const float big = ax > ay ? ax : ay;
    float x = 1.0f, y = 0.0f;
    if (big > 0.0f) {
        float inv;
        x = d[0] / big;
        y = d[1] / big;
        inv = 1.0f / sqrtf(x * x + y * y);
        x *= inv;
        y *= inv;
    }
    out[0] = x;
    out[1] = -y;
    out[2] = y;
    out[3] = x;
}

/* The angle in [0, pi] between a and b (any lengths): atan2(|a x b|, a . b), accurate near 0
   and pi where acos(dot(normalize(a), normalize(b))) loses half its digits. */
TRIGFREE_FN float trigfree_angle_between(const float a[3], const float b[3])
{
    const float x = a[1] * b[2] - a[2] * b[1];
    const float y = a[2] * b[0] - a[0] * b[2];
    const float z = a[0] * b[1] - a[1] * b[0];
    return atan2f(sqrtf(x * x + y * y + z * z), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

/* The 2D angle in [0, pi] between a and b: the perp-dot |a.x b.y - a.y b.x| is |a x b|. */
TRIGFREE_FN float trigfree_angle_between2(const float a[2], const float b[2])
{
    return atan2f(fabsf(a[0] * b[1] - a[1] * b[0]), a[0] * b[0] + a[1] * b[1]);
}

/* v snapped in place to the nearest of the 4 axis directions (step pi/2): the larger of
   |v.x|, |v.y| wins, ties go to x. Any non-zero length; v = (0, 0) gives (1, 0), like
   atan2(0, 0) = 0. Signed zeros count as positive. */
TRIGFREE_FN void trigfree_snap4(float v[2])
{
    if (fabsf(v[0]) >= fabsf(v[1])) {
        v[0] = v[0] >= 0.0f ? 1.0f : -1.0f;
        v[1] = 0.0f;
    } else {
        v[1] = v[1] >= 0.0f ? 1.0f : -1.0f;
        v[0] = 0.0f;
    }
}

/* v snapped in place to the nearest of the 8 directions at multiples of pi/4, for ANY length:
   sign and ratio tests only. |y| <= tan(pi/8) |x| is the sector of the x axis, |x| <= tan(pi/8) |y|
   that of the y axis, the rest a diagonal (sqrt(1/2) times the signs). tan(pi/8) = sqrt(2) - 1 is
   correctly rounded in each type, and rounding t |x| moves the boundary by at most about 1 ulp of
   the ratio. Measured against the exact nearest direction (bench/snap.py): of 10^7 vectors of
   lengths 1e-30 to 1e30, 0 wrong in float and in double; of 10^6 within 1e-6 rad (float) or
   1e-14 rad (double) of a boundary, 1.0% and 0.06% wrong, where the atan2 form is 2.2% and 1.2%
   wrong. Like the atan2/round/cos/sin snap it
   replaces, the result is a unit vector whatever the length. v = (0, 0) gives (1, 0), like
   atan2(0, 0) = 0; the signs are copied with copysign, so signed zeros go where atan2's do
   ((-0, 0) gives (-1, 0), like atan2(0, -0) = pi). A computed tie (|y| == t |x| after rounding)
   goes to the axis; the atan2 form rounds its ties (pi/8 + k pi/4 after ITS rounding) half away
   from zero, i.e. to the diagonal at +-pi/8 and +-5pi/8 and to the axis at +-3pi/8 and +-7pi/8.
   No float vector lies exactly on a boundary (tan(pi/8) is irrational): both forms decide the
   vectors within about 1 ulp of one by their own rounding. NaN gives a diagonal.
   (The catalog's grid snap, round(v * 1.30656296) with 1.30656296 = 1 / (2 sin(pi/8)), then
   sqrt(1/2) on diagonals, is right only for unit v: a caller had to normalize first, and with
   hypotf that was only 1.26x faster than atan2/round/cos/sin at g++ -O2 (1.69x -ffast-math),
   where this form is 5.25x (4.92x), measured side by side.) */
TRIGFREE_FN void trigfree_snap8(float v[2])
{
    const float ax = fabsf(v[0]), ay = fabsf(v[1]);
    const int x_axis = ay <= 0.41421356237309504880f * ax, y_axis = !x_axis && ax <= 0.41421356237309504880f * ay;
    /* selects, not branches: the compiler makes them conditional moves (random sectors would
       mispredict branches) */
    const float kx = x_axis ? 1.0f : (y_axis ? 0.0f : 0.70710678118654752f);
    const float ky = x_axis ? 0.0f : (y_axis ? 1.0f : 0.70710678118654752f);
    v[0] = copysignf(kx, v[0]);
    v[1] = copysignf(ky, v[1]);
}

/* ---- double ------------------------------------------------------------------------------ */

/* A unit vector orthogonal to the unit vector n: the first column of
   trigfree_basis_from_direction_d (n.z >= 0 and n.z < 0 use two different formulas). */
TRIGFREE_FN void trigfree_detail_perpendicular_d(const double n[3], double out[3])
{
    const double s = n[2] >= 0.0 ? 1.0 : -1.0;
    const double a = -1.0 / (s + n[2]);
    const double b = n[0] * n[1] * a;
    out[0] = 1.0 + s * n[0] * n[0] * a;
    out[1] = s * b;
    out[2] = -s * n[0];
}

/* Orthonormal right-handed basis (t, b, n) around the unit vector n, from the formula of
   Duff et al. 2017 ("Building an orthonormal basis, revisited"). Continuous everywhere except
   across the plane n.z = 0, where the sign s of n.z flips (the basis turns there). */
TRIGFREE_FN void trigfree_basis_from_direction_d(const double n[3], double t[3], double b[3])
{
    const double s = n[2] >= 0.0 ? 1.0 : -1.0;
    const double a = -1.0 / (s + n[2]);
    const double k = n[0] * n[1] * a;
    t[0] = 1.0 + s * n[0] * n[0] * a;
    t[1] = s * k;
    t[2] = -s * n[0];
    b[0] = k;
    b[1] = s + n[1] * n[1] * a;
    b[2] = -n[1];
}

/* The rotation R with R*from = to for unit vectors, row-major in out[9] (out[3*i + j] is row i,
   column j; R acts on column vectors). v = from x to, c = from . to, n = v made orthogonal to
   from (v's rounding error is not; n = v in exact arithmetic):
     c >= 0: R = c I + [v]x + n n^T / (1 + c)         (the direct formula: 1 + c >= 1)
     c <  0: R = c I + [v]x + n n^T (1 - c) / |n|^2   (Rodrigues' formula with the axis n / |n|)
   The two are the same matrix (|v|^2 = (1 - c)(1 + c)), the minimal rotation about from x to, so
   R is continuous across c = 0; the second never divides by 1 + c, and stays a proper rotation
   (det +1, R^T R = I: within 10 eps measured, float and double) up to exactly anti-parallel
   inputs. There (|n|^2 <=
   1e-30, where n is rounding noise) R is the half turn 2 p p^T - I about a unit p orthogonal to
   from. One division, selected without a branch: a branch on the sign of c mispredicts half the
   time on random directions. */
TRIGFREE_FN void trigfree_rotation_align_d(const double from[3], const double to[3], double out[9])
{
    const double vx = from[1] * to[2] - from[2] * to[1];
    const double vy = from[2] * to[0] - from[0] * to[2];
    const double vz = from[0] * to[1] - from[1] * to[0];
    const double c = from[0] * to[0] + from[1] * to[1] + from[2] * to[2];
    const double d = vx * from[0] + vy * from[1] + vz * from[2];
    /* 1 for c >= +0, else 0: the select as arithmetic (exact), which compilers keep branch-free.
       At c = -0 either formula is right. */
    const double up = 0.5 + 0.5 * copysign(1.0, c);
    double n[3], nn, den, k;
    n[0] = vx - d * from[0];
    n[1] = vy - d * from[1];
    n[2] = vz - d * from[2];
    nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    den = up * (1.0 + c) + (1.0 - up) * nn; /* 1 + c >= 1 when c >= 0, |n|^2 otherwise */
    k = (1.0 - (1.0 - up) * c) / den;
    if (!(den > 1e-30)) {
        trigfree_detail_perpendicular_d(from, n);
        k = 1.0 - c;
    }
    out[0] = n[0] * n[0] * k + c;
    out[1] = n[0] * n[1] * k - vz;
    out[2] = n[0] * n[2] * k + vy;
    out[3] = n[1] * n[0] * k + vz;
    out[4] = n[1] * n[1] * k + c;
    out[5] = n[1] * n[2] * k - vx;
    out[6] = n[2] * n[0] * k - vy;
    out[7] = n[2] * n[1] * k + vx;
    out[8] = n[2] * n[2] * k + c;
}

/* Shared by both quaternion functions: m = |u||v| (1 for unit inputs), s = u x v, c = u . v.
   n = s made orthogonal to u (n = s in exact arithmetic; s's rounding error is not orthogonal).
   c >= 0: q = (m + c, n), normalized.
   c <  0: q = (|n|^2 / (m - c), n), normalized. The same quaternion
   (|s|^2 = (m - c)(m + c)) without the cancellation in m + c: the half turn about n composed
   with the direct quaternion of -u onto v. Exactly anti-parallel (|n|^2 <= 1e-30 m^2, i.e. an
   angle within 1e-15 of pi, where n is rounding noise): the half turn (0, p) about a unit p
   orthogonal to u. mm = m * m = |u|^2 |v|^2. */
TRIGFREE_FN void trigfree_detail_quat_d(const double u[3], const double v[3], double m, double uu, double mm, double q[4])
{
    const double sx = u[1] * v[2] - u[2] * v[1];
    const double sy = u[2] * v[0] - u[0] * v[2];
    const double sz = u[0] * v[1] - u[1] * v[0];
    const double c = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    /* n: s made orthogonal to u (harmless for c >= 0, where s is accurate anyway) */
    const double d = (sx * u[0] + sy * u[1] + sz * u[2]) / uu;
    const double nx = sx - d * u[0], ny = sy - d * u[1], nz = sz - d * u[2];
    const double nn = nx * nx + ny * ny + nz * nz;
    /* 1 for c >= +0, else 0: the two cases selected by arithmetic (exact), no branch to mispredict */
    const double up = 0.5 + 0.5 * copysign(1.0, c);
    double inv;
    q[0] = up * (m + c) + (1.0 - up) * (nn / (m - c + up));
    q[1] = nx;
    q[2] = ny;
    q[3] = nz;
    if (!(nn > 1e-30 * mm) && up < 0.5) {
        const double r = 1.0 / sqrt(uu);
        const double unit[3] = {u[0] * r, u[1] * r, u[2] * r};
        q[0] = 0.0;
        trigfree_detail_perpendicular_d(unit, q + 1);
    }
    inv = 1.0 / sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    q[0] *= inv;
    q[1] *= inv;
    q[2] *= inv;
    q[3] *= inv;
}

/* The unit quaternion (w, x, y, z) rotating the unit vector u onto the unit vector v. */
TRIGFREE_FN void trigfree_quat_from_to_unit_d(const double u[3], const double v[3], double out_wxyz[4])
{
    trigfree_detail_quat_d(u, v, 1.0, 1.0, 1.0, out_wxyz);
}

/* The unit quaternion (w, x, y, z) rotating the direction of u onto the direction of v, for
   vectors of any non-zero length (in float, |u| |v| within about 1e-15 .. 1e15 so that |u|^2 |v|^2
   neither overflows nor underflows); a zero vector gives NaN. */
TRIGFREE_FN void trigfree_quat_from_to_d(const double u[3], const double v[3], double out_wxyz[4])
{
    const double uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    const double vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    trigfree_detail_quat_d(u, v, sqrt(uu * vv), uu, uu * vv, out_wxyz);
}

/* The 2D rotation whose first column is normalize(d) (the rotation by atan2(d.y, d.x)),
   row-major: out = {x, -y, y, x}. Any length works (d is scaled by its largest component
   first, so tiny and huge vectors neither underflow nor overflow). d = (0, 0) gives the
   identity, the rotation by atan2(0, 0) = 0. */
TRIGFREE_FN void trigfree_rotation_from_direction_d(const double d[2], double out[4])
{
    const double ax = fabs(d[0]), ay = fabs(d[1]);
    const double big = ax > ay ? ax : ay;
    double x = 1.0, y = 0.0;
    if (big > 0.0) {
        double inv;
        x = d[0] / big;
        y = d[1] / big;
        inv = 1.0 / sqrt(x * x + y * y);
        x *= inv;
        y *= inv;
    }
    out[0] = x;
    out[1] = -y;
    out[2] = y;
    out[3] = x;
}

/* The angle in [0, pi] between a and b (any lengths): atan2(|a x b|, a . b), accurate near 0
   and pi where acos(dot(normalize(a), normalize(b))) loses half its digits. */
TRIGFREE_FN double trigfree_angle_between_d(const double a[3], const double b[3])
{
    const double x = a[1] * b[2] - a[2] * b[1];
    const double y = a[2] * b[0] - a[0] * b[2];
    const double z = a[0] * b[1] - a[1] * b[0];
    return atan2(sqrt(x * x + y * y + z * z), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

/* The 2D angle in [0, pi] between a and b: the perp-dot |a.x b.y - a.y b.x| is |a x b|. */
TRIGFREE_FN double trigfree_angle_between2_d(const double a[2], const double b[2])
{
    return atan2(fabs(a[0] * b[1] - a[1] * b[0]), a[0] * b[0] + a[1] * b[1]);
}

/* v snapped in place to the nearest of the 4 axis directions (step pi/2): the larger of
   |v.x|, |v.y| wins, ties go to x. Any non-zero length; v = (0, 0) gives (1, 0), like
   atan2(0, 0) = 0. Signed zeros count as positive. */
TRIGFREE_FN void trigfree_snap4_d(double v[2])
{
    if (fabs(v[0]) >= fabs(v[1])) {
        v[0] = v[0] >= 0.0 ? 1.0 : -1.0;
        v[1] = 0.0;
    } else {
        v[1] = v[1] >= 0.0 ? 1.0 : -1.0;
        v[0] = 0.0;
    }
}

/* v snapped in place to the nearest of the 8 directions at multiples of pi/4, for ANY length:
   sign and ratio tests only. |y| <= tan(pi/8) |x| is the sector of the x axis, |x| <= tan(pi/8) |y|
   that of the y axis, the rest a diagonal (sqrt(1/2) times the signs). tan(pi/8) = sqrt(2) - 1 is
   correctly rounded in each type, and rounding t |x| moves the boundary by at most about 1 ulp of
   the ratio. Measured against the exact nearest direction (bench/snap.py): of 10^7 vectors of
   lengths 1e-30 to 1e30, 0 wrong in float and in double; of 10^6 within 1e-6 rad (float) or
   1e-14 rad (double) of a boundary, 1.0% and 0.06% wrong, where the atan2 form is 2.2% and 1.2%
   wrong. Like the atan2/round/cos/sin snap it
   replaces, the result is a unit vector whatever the length. v = (0, 0) gives (1, 0), like
   atan2(0, 0) = 0; the signs are copied with copysign, so signed zeros go where atan2's do
   ((-0, 0) gives (-1, 0), like atan2(0, -0) = pi). A computed tie (|y| == t |x| after rounding)
   goes to the axis; the atan2 form rounds its ties (pi/8 + k pi/4 after ITS rounding) half away
   from zero, i.e. to the diagonal at +-pi/8 and +-5pi/8 and to the axis at +-3pi/8 and +-7pi/8.
   No float vector lies exactly on a boundary (tan(pi/8) is irrational): both forms decide the
   vectors within about 1 ulp of one by their own rounding. NaN gives a diagonal.
   (The catalog's grid snap, round(v * 1.30656296) with 1.30656296 = 1 / (2 sin(pi/8)), then
   sqrt(1/2) on diagonals, is right only for unit v: a caller had to normalize first, and with
   hypotf that was only 1.26x faster than atan2/round/cos/sin at g++ -O2 (1.69x -ffast-math),
   where this form is 5.25x (4.92x), measured side by side.) */
TRIGFREE_FN void trigfree_snap8_d(double v[2])
{
    const double ax = fabs(v[0]), ay = fabs(v[1]);
    const int x_axis = ay <= 0.41421356237309504880 * ax, y_axis = !x_axis && ax <= 0.41421356237309504880 * ay;
    /* selects, not branches: the compiler makes them conditional moves (random sectors would
       mispredict branches) */
    const double kx = x_axis ? 1.0 : (y_axis ? 0.0 : 0.70710678118654752);
    const double ky = x_axis ? 0.0 : (y_axis ? 1.0 : 0.70710678118654752);
    v[0] = copysign(kx, v[0]);
    v[1] = copysign(ky, v[1]);
}
/* END GENERATED CORE */

#ifdef __cplusplus
#include <type_traits>
#include <utility>

namespace trigfree {
namespace detail {

// The working precision for a vector whose components are T: double for double and long
// double, float for everything else (float, half types, integers).
template <class T>
using work_t = std::conditional_t<std::is_same<std::decay_t<T>, double>::value ||
                                      std::is_same<std::decay_t<T>, long double>::value,
                                  double, float>;

template <class V, class = void>
struct has_xy : std::false_type {};
template <class V>
struct has_xy<V, std::void_t<decltype(std::declval<const V&>().x + std::declval<const V&>().y)>>
    : std::is_arithmetic<std::decay_t<decltype(std::declval<const V&>().x)>> {};
template <class V, class = void>
struct has_xyz : std::false_type {};
template <class V>
struct has_xyz<V, std::void_t<decltype(std::declval<const V&>().z)>>
    : std::integral_constant<bool, has_xy<V>::value &&
                                       std::is_arithmetic<std::decay_t<decltype(std::declval<const V&>().z)>>::value> {};

// Enable only for vector types with arithmetic .x .y (.z) members, so that the overloads for
// Eigen (whose x() is a function) are the only candidates for Eigen vectors.
template <class V>
using xy_t = std::enable_if_t<has_xy<V>::value && !has_xyz<V>::value, work_t<decltype(std::declval<const V&>().x)>>;
template <class V>
using xyz_t = std::enable_if_t<has_xyz<V>::value, work_t<decltype(std::declval<const V&>().x)>>;
template <class V>
using any_xy_t = std::enable_if_t<has_xy<V>::value, work_t<decltype(std::declval<const V&>().x)>>;

inline void rotation_align(const float f[3], const float t[3], float r[9]) { trigfree_rotation_align(f, t, r); }
inline void rotation_align(const double f[3], const double t[3], double r[9]) { trigfree_rotation_align_d(f, t, r); }
inline void quat_from_to_unit(const float u[3], const float v[3], float q[4]) { trigfree_quat_from_to_unit(u, v, q); }
inline void quat_from_to_unit(const double u[3], const double v[3], double q[4]) { trigfree_quat_from_to_unit_d(u, v, q); }
inline void quat_from_to(const float u[3], const float v[3], float q[4]) { trigfree_quat_from_to(u, v, q); }
inline void quat_from_to(const double u[3], const double v[3], double q[4]) { trigfree_quat_from_to_d(u, v, q); }
inline void rotation_from_direction(const float d[2], float r[4]) { trigfree_rotation_from_direction(d, r); }
inline void rotation_from_direction(const double d[2], double r[4]) { trigfree_rotation_from_direction_d(d, r); }
inline void basis_from_direction(const float n[3], float t[3], float b[3]) { trigfree_basis_from_direction(n, t, b); }
inline void basis_from_direction(const double n[3], double t[3], double b[3]) { trigfree_basis_from_direction_d(n, t, b); }
inline float angle_between(const float a[3], const float b[3]) { return trigfree_angle_between(a, b); }
inline double angle_between(const double a[3], const double b[3]) { return trigfree_angle_between_d(a, b); }
inline float angle_between2(const float a[2], const float b[2]) { return trigfree_angle_between2(a, b); }
inline double angle_between2(const double a[2], const double b[2]) { return trigfree_angle_between2_d(a, b); }
inline void snap4(float v[2]) { trigfree_snap4(v); }
inline void snap4(double v[2]) { trigfree_snap4_d(v); }
inline void snap8(float v[2]) { trigfree_snap8(v); }
inline void snap8(double v[2]) { trigfree_snap8_d(v); }

template <class W, class V>
struct array3 {
    W a[3];
    explicit array3(const V& v) : a{W(v.x), W(v.y), W(v.z)} {}
};
template <class W, class V>
struct array2 {
    W a[2];
    explicit array2(const V& v) : a{W(v.x), W(v.y)} {}
};

}  // namespace detail

// R with R*from = to (unit vectors), as M{nine scalars row by row}.
template <class M, class V, class W = detail::xyz_t<V>>
M rotation_align_rows(const V& from, const V& to) {
    W r[9];
    detail::rotation_align(detail::array3<W, V>(from).a, detail::array3<W, V>(to).a, r);
    return M{r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]};
}

// R with R*from = to (unit vectors), as M{nine scalars column by column} (glm's and GLSL's order).
template <class M, class V, class W = detail::xyz_t<V>>
M rotation_align_cols(const V& from, const V& to) {
    W r[9];
    detail::rotation_align(detail::array3<W, V>(from).a, detail::array3<W, V>(to).a, r);
    return M{r[0], r[3], r[6], r[1], r[4], r[7], r[2], r[5], r[8]};
}

// The unit quaternion rotating the unit vector u onto the unit vector v, as Q{w, x, y, z}.
template <class Q, class V, class W = detail::xyz_t<V>>
Q quat_from_to_unit_wxyz(const V& u, const V& v) {
    W q[4];
    detail::quat_from_to_unit(detail::array3<W, V>(u).a, detail::array3<W, V>(v).a, q);
    return Q{q[0], q[1], q[2], q[3]};
}

// The same as Q{x, y, z, w}.
template <class Q, class V, class W = detail::xyz_t<V>>
Q quat_from_to_unit_xyzw(const V& u, const V& v) {
    W q[4];
    detail::quat_from_to_unit(detail::array3<W, V>(u).a, detail::array3<W, V>(v).a, q);
    return Q{q[1], q[2], q[3], q[0]};
}

// The unit quaternion rotating the direction of u onto that of v (any non-zero lengths), Q{w, x, y, z}.
template <class Q, class V, class W = detail::xyz_t<V>>
Q quat_from_to_wxyz(const V& u, const V& v) {
    W q[4];
    detail::quat_from_to(detail::array3<W, V>(u).a, detail::array3<W, V>(v).a, q);
    return Q{q[0], q[1], q[2], q[3]};
}

// The same as Q{x, y, z, w}.
template <class Q, class V, class W = detail::xyz_t<V>>
Q quat_from_to_xyzw(const V& u, const V& v) {
    W q[4];
    detail::quat_from_to(detail::array3<W, V>(u).a, detail::array3<W, V>(v).a, q);
    return Q{q[1], q[2], q[3], q[0]};
}

// The 2D rotation whose first column is normalize(d), as M2{r00, r01, r10, r11}; d = 0: identity.
template <class M2, class V2, class W = detail::xy_t<V2>>
M2 rotation_from_direction_rows(const V2& d) {
    W r[4];
    detail::rotation_from_direction(detail::array2<W, V2>(d).a, r);
    return M2{r[0], r[1], r[2], r[3]};
}

// The same column by column: M2{r00, r10, r01, r11} = M2{x, y, -y, x}.
template <class M2, class V2, class W = detail::xy_t<V2>>
M2 rotation_from_direction_cols(const V2& d) {
    W r[4];
    detail::rotation_from_direction(detail::array2<W, V2>(d).a, r);
    return M2{r[0], r[2], r[1], r[3]};
}

// Orthonormal right-handed t, b around the unit vector n (written into t and b).
template <class V, class W = detail::xyz_t<V>>
void basis_from_direction(const V& n, V& t, V& b) {
    W tt[3], bb[3];
    detail::basis_from_direction(detail::array3<W, V>(n).a, tt, bb);
    t = V{tt[0], tt[1], tt[2]};
    b = V{bb[0], bb[1], bb[2]};
}

// The matrix with columns t, b, n, as M{nine scalars row by row}.
template <class M, class V, class W = detail::xyz_t<V>>
M basis_from_direction_rows(const V& n) {
    W t[3], b[3];
    const detail::array3<W, V> nn(n);
    detail::basis_from_direction(nn.a, t, b);
    return M{t[0], b[0], nn.a[0], t[1], b[1], nn.a[1], t[2], b[2], nn.a[2]};
}

// The matrix with columns t, b, n, as M{t.x, t.y, t.z, b.x, ..., n.z} (column by column).
template <class M, class V, class W = detail::xyz_t<V>>
M basis_from_direction_cols(const V& n) {
    W t[3], b[3];
    const detail::array3<W, V> nn(n);
    detail::basis_from_direction(nn.a, t, b);
    return M{t[0], t[1], t[2], b[0], b[1], b[2], nn.a[0], nn.a[1], nn.a[2]};
}

// The angle in [0, pi] between 3D vectors: atan2(|a x b|, a . b).
template <class V>
detail::xyz_t<V> angle_between(const V& a, const V& b) {
    using W = detail::xyz_t<V>;
    return detail::angle_between(detail::array3<W, V>(a).a, detail::array3<W, V>(b).a);
}

// The angle in [0, pi] between 2D vectors: atan2(|perp-dot|, a . b).
template <class V2>
detail::xy_t<V2> angle_between(const V2& a, const V2& b) {
    using W = detail::xy_t<V2>;
    return detail::angle_between2(detail::array2<W, V2>(a).a, detail::array2<W, V2>(b).a);
}

// v snapped to the nearest of the 4 axis directions (any length; (0, 0) -> (1, 0)).
template <class V2, class W = detail::any_xy_t<V2>>
V2 snap4(const V2& v) {
    detail::array2<W, V2> s(v);
    detail::snap4(s.a);
    return V2{s.a[0], s.a[1]};
}

// v snapped to the nearest of the 8 directions at multiples of pi/4 (any length; (0, 0) -> (1, 0)).
template <class V2, class W = detail::any_xy_t<V2>>
V2 snap8(const V2& v) {
    detail::array2<W, V2> s(v);
    detail::snap8(s.a);
    return V2{s.a[0], s.a[1]};
}

}  // namespace trigfree
#endif /* __cplusplus */
#endif /* TRIGFREE_H */

/* The glm and Eigen overloads sit outside the main guard: including this header again after
   glm or Eigen adds them, each once. */
#if defined(__cplusplus) && (defined(GLM_VERSION) || defined(GLM_SETUP_INCLUDED)) && !defined(TRIGFREE_GLM)
#define TRIGFREE_GLM
#include <glm/gtc/quaternion.hpp>

namespace trigfree {
namespace detail {
template <class M, class W>
M glm_from_rows(const W* r, int n) {
    M m(W(1));
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) m[j][i] = r[n * i + j];  // glm indexes m[column][row]
    return m;
}
template <class Q, class W>
Q glm_quat(const W* q) {
    Q out;  // members, not the constructor: its argument order depends on GLM_FORCE_QUAT_DATA_*
    out.w = q[0];
    out.x = q[1];
    out.y = q[2];
    out.z = q[3];
    return out;
}
}  // namespace detail

inline glm::mat3 rotation_align(const glm::vec3& from, const glm::vec3& to) {
    float r[9];
    detail::rotation_align(&from.x, &to.x, r);
    return detail::glm_from_rows<glm::mat3>(r, 3);
}
inline glm::dmat3 rotation_align(const glm::dvec3& from, const glm::dvec3& to) {
    double r[9];
    detail::rotation_align(&from.x, &to.x, r);
    return detail::glm_from_rows<glm::dmat3>(r, 3);
}
inline glm::quat quat_from_to_unit(const glm::vec3& u, const glm::vec3& v) {
    float q[4];
    detail::quat_from_to_unit(&u.x, &v.x, q);
    return detail::glm_quat<glm::quat>(q);
}
inline glm::dquat quat_from_to_unit(const glm::dvec3& u, const glm::dvec3& v) {
    double q[4];
    detail::quat_from_to_unit(&u.x, &v.x, q);
    return detail::glm_quat<glm::dquat>(q);
}
inline glm::quat quat_from_to(const glm::vec3& u, const glm::vec3& v) {
    float q[4];
    detail::quat_from_to(&u.x, &v.x, q);
    return detail::glm_quat<glm::quat>(q);
}
inline glm::dquat quat_from_to(const glm::dvec3& u, const glm::dvec3& v) {
    double q[4];
    detail::quat_from_to(&u.x, &v.x, q);
    return detail::glm_quat<glm::dquat>(q);
}
inline glm::mat2 rotation_from_direction(const glm::vec2& d) {
    float r[4];
    detail::rotation_from_direction(&d.x, r);
    return detail::glm_from_rows<glm::mat2>(r, 2);
}
inline glm::dmat2 rotation_from_direction(const glm::dvec2& d) {
    double r[4];
    detail::rotation_from_direction(&d.x, r);
    return detail::glm_from_rows<glm::dmat2>(r, 2);
}
inline glm::mat3 basis_from_direction(const glm::vec3& n) {
    glm::vec3 t, b;
    basis_from_direction(n, t, b);
    return glm::mat3(t, b, n);  // glm takes columns
}
inline glm::dmat3 basis_from_direction(const glm::dvec3& n) {
    glm::dvec3 t, b;
    basis_from_direction(n, t, b);
    return glm::dmat3(t, b, n);
}
}  // namespace trigfree
#endif /* glm */

#if defined(__cplusplus) && defined(EIGEN_WORLD_VERSION) && !defined(TRIGFREE_EIGEN)
#define TRIGFREE_EIGEN
#include <Eigen/Geometry>

namespace trigfree {
namespace detail {
template <class W>
struct eigen3 {
    W a[3];
    explicit eigen3(const Eigen::Matrix<W, 3, 1>& v) : a{v.x(), v.y(), v.z()} {}
};
template <class W>
struct eigen2 {
    W a[2];
    explicit eigen2(const Eigen::Matrix<W, 2, 1>& v) : a{v.x(), v.y()} {}
};
template <class W>
Eigen::Matrix<W, 3, 3> eigen_rotation_align(const Eigen::Matrix<W, 3, 1>& from, const Eigen::Matrix<W, 3, 1>& to) {
    W r[9];
    rotation_align(eigen3<W>(from).a, eigen3<W>(to).a, r);
    Eigen::Matrix<W, 3, 3> m;
    m << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];  // the comma initializer reads rows
    return m;
}
template <class W>
Eigen::Quaternion<W> eigen_quat(const W* q) {
    return Eigen::Quaternion<W>(q[0], q[1], q[2], q[3]);  // Eigen's constructor takes (w, x, y, z)
}
}  // namespace detail

inline Eigen::Matrix3f rotation_align(const Eigen::Vector3f& from, const Eigen::Vector3f& to) {
    return detail::eigen_rotation_align<float>(from, to);
}
inline Eigen::Matrix3d rotation_align(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
    return detail::eigen_rotation_align<double>(from, to);
}
inline Eigen::Quaternionf quat_from_to_unit(const Eigen::Vector3f& u, const Eigen::Vector3f& v) {
    float q[4];
    detail::quat_from_to_unit(detail::eigen3<float>(u).a, detail::eigen3<float>(v).a, q);
    return detail::eigen_quat(q);
}
inline Eigen::Quaterniond quat_from_to_unit(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    double q[4];
    detail::quat_from_to_unit(detail::eigen3<double>(u).a, detail::eigen3<double>(v).a, q);
    return detail::eigen_quat(q);
}
inline Eigen::Quaternionf quat_from_to(const Eigen::Vector3f& u, const Eigen::Vector3f& v) {
    float q[4];
    detail::quat_from_to(detail::eigen3<float>(u).a, detail::eigen3<float>(v).a, q);
    return detail::eigen_quat(q);
}
inline Eigen::Quaterniond quat_from_to(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    double q[4];
    detail::quat_from_to(detail::eigen3<double>(u).a, detail::eigen3<double>(v).a, q);
    return detail::eigen_quat(q);
}
inline Eigen::Matrix2f rotation_from_direction(const Eigen::Vector2f& d) {
    float r[4];
    detail::rotation_from_direction(detail::eigen2<float>(d).a, r);
    return (Eigen::Matrix2f() << r[0], r[1], r[2], r[3]).finished();
}
inline Eigen::Matrix2d rotation_from_direction(const Eigen::Vector2d& d) {
    double r[4];
    detail::rotation_from_direction(detail::eigen2<double>(d).a, r);
    return (Eigen::Matrix2d() << r[0], r[1], r[2], r[3]).finished();
}
inline Eigen::Matrix3f basis_from_direction(const Eigen::Vector3f& n) {
    float t[3], b[3];
    detail::basis_from_direction(detail::eigen3<float>(n).a, t, b);
    return (Eigen::Matrix3f() << t[0], b[0], n.x(), t[1], b[1], n.y(), t[2], b[2], n.z()).finished();
}
inline Eigen::Matrix3d basis_from_direction(const Eigen::Vector3d& n) {
    double t[3], b[3];
    detail::basis_from_direction(detail::eigen3<double>(n).a, t, b);
    return (Eigen::Matrix3d() << t[0], b[0], n.x(), t[1], b[1], n.y(), t[2], b[2], n.z()).finished();
}
inline float angle_between(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return detail::angle_between(detail::eigen3<float>(a).a, detail::eigen3<float>(b).a);
}
inline double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return detail::angle_between(detail::eigen3<double>(a).a, detail::eigen3<double>(b).a);
}
inline float angle_between(const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return detail::angle_between2(detail::eigen2<float>(a).a, detail::eigen2<float>(b).a);
}
inline double angle_between(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return detail::angle_between2(detail::eigen2<double>(a).a, detail::eigen2<double>(b).a);
}
inline Eigen::Vector2f snap4(const Eigen::Vector2f& v) {
    detail::eigen2<float> s(v);
    detail::snap4(s.a);
    return Eigen::Vector2f(s.a[0], s.a[1]);
}
inline Eigen::Vector2d snap4(const Eigen::Vector2d& v) {
    detail::eigen2<double> s(v);
    detail::snap4(s.a);
    return Eigen::Vector2d(s.a[0], s.a[1]);
}
inline Eigen::Vector2f snap8(const Eigen::Vector2f& v) {
    detail::eigen2<float> s(v);
    detail::snap8(s.a);
    return Eigen::Vector2f(s.a[0], s.a[1]);
}
inline Eigen::Vector2d snap8(const Eigen::Vector2d& v) {
    detail::eigen2<double> s(v);
    detail::snap8(s.a);
    return Eigen::Vector2d(s.a[0], s.a[1]);
}
}  // namespace trigfree
#endif /* Eigen */
