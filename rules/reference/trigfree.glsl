// trigfree.glsl - rotations, quaternions, bases, angles and snaps built from dot and cross
// products, without trigonometry. Shipped with notrig (`notrig reference --lang glsl` prints it);
// MIT licence. GLSL 3.30 / ES 3.00 and later.
//
// Conventions: R * v with column vectors; mat3(...) takes COLUMNS, so each matrix below is built
// from its columns. Quaternions are vec4(x, y, z, w): xyz the vector part, w the scalar part.
// rotation_align, quat_from_to_unit and basis_from_direction need unit vectors.
//
// Each function sits between `// trigfree:begin NAME` and `// trigfree:end NAME`, inside an
// #ifndef guard, so that notrig can paste any of them (with the helpers it calls) into a shader
// more than once without a redefinition.

// trigfree:begin trigfree_perpendicular
#ifndef TRIGFREE_PERPENDICULAR
#define TRIGFREE_PERPENDICULAR
// A unit vector orthogonal to the unit vector n (the t of basis_from_direction).
vec3 trigfree_perpendicular(vec3 n)
{
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    return vec3(1.0 + s * n.x * n.x * a, s * n.x * n.y * a, -s * n.x);
}
#endif
// trigfree:end trigfree_perpendicular

// trigfree:begin rotation_align
#ifndef TRIGFREE_ROTATION_ALIGN
#define TRIGFREE_ROTATION_ALIGN
// The rotation R with R * from = to, for unit vectors; a proper rotation everywhere.
// v = from x to, c = from . to, n = v made orthogonal to from (v's rounding error is not).
// c >= 0: R = c I + [v]x + n n^T / (1 + c). c < 0: the same matrix as Rodrigues' formula
// c I + [v]x + n n^T (1 - c) / |n|^2, which never divides by 1 + c. Both are the minimal
// rotation, so R is continuous at c = 0; exactly anti-parallel inputs (|n|^2 <= 1e-30) give the
// half turn about a unit vector orthogonal to from.
mat3 rotation_align(vec3 from, vec3 to)
{
    vec3 v = cross(from, to);
    float c = dot(from, to);
    vec3 n = v - dot(v, from) * from;
    float nn = dot(n, n);
    float k = c >= 0.0 ? 1.0 / (1.0 + c) : (1.0 - c) / nn;
    if (c < 0.0 && !(nn > 1e-30)) {
        n = trigfree_perpendicular(from);
        k = 1.0 - c;
    }
    return outerProduct(n, n * k) + mat3(c, v.z, -v.y, -v.z, c, v.x, v.y, -v.x, c);  // columns
}
#endif
// trigfree:end rotation_align

// trigfree:begin trigfree_quat
#ifndef TRIGFREE_QUAT
#define TRIGFREE_QUAT
// The shared body of the quaternion functions: m = |u||v|, uu = |u|^2, mm = m * m. c >= 0:
// (s, m + c) normalized, s = u x v. c < 0: (n, |n|^2 / (m - c)) normalized with n = s made
// orthogonal to u: the same quaternion (|s|^2 = (m - c)(m + c)) without the cancellation in
// m + c. Exactly anti-parallel (|n|^2 <= 1e-30 mm: n is rounding noise): (p, 0), the half turn
// about a unit p orthogonal to u.
vec4 trigfree_quat(vec3 u, vec3 v, float m, float uu, float mm)
{
    vec3 s = cross(u, v);
    float c = dot(u, v);
    vec4 q = vec4(s, m + c);
    if (c < 0.0) {
        vec3 n = s - (dot(s, u) / uu) * u;
        float nn = dot(n, n);
        q = nn > 1e-30 * mm ? vec4(n, nn / (m - c)) : vec4(trigfree_perpendicular(u * inversesqrt(uu)), 0.0);
    }
    return q * inversesqrt(dot(q, q));
}
#endif
// trigfree:end trigfree_quat

// trigfree:begin quat_from_to_unit
#ifndef TRIGFREE_QUAT_FROM_TO_UNIT
#define TRIGFREE_QUAT_FROM_TO_UNIT
// The unit quaternion vec4(xyz, w) rotating the unit vector u onto the unit vector v.
vec4 quat_from_to_unit(vec3 u, vec3 v)
{
    return trigfree_quat(u, v, 1.0, 1.0, 1.0);
}
#endif
// trigfree:end quat_from_to_unit

// trigfree:begin quat_from_to
#ifndef TRIGFREE_QUAT_FROM_TO
#define TRIGFREE_QUAT_FROM_TO
// The unit quaternion vec4(xyz, w) rotating the direction of u onto the direction of v, any
// non-zero lengths (|u| |v| within about 1e-15 .. 1e15, so that |u|^2 |v|^2 neither overflows
// nor underflows); a zero vector gives NaN.
vec4 quat_from_to(vec3 u, vec3 v)
{
    float uu = dot(u, u);
    float mm = uu * dot(v, v);
    return trigfree_quat(u, v, sqrt(mm), uu, mm);
}
#endif
// trigfree:end quat_from_to

// trigfree:begin rotation_from_direction
#ifndef TRIGFREE_ROTATION_FROM_DIRECTION
#define TRIGFREE_ROTATION_FROM_DIRECTION
// The 2D rotation whose first column is normalize(d) (the rotation by atan(d.y, d.x)); any
// length (scaled by its largest component first); d = (0, 0) gives the identity, like
// atan(0, 0) = 0.
mat2 rotation_from_direction(vec2 d)
{
    float big = max(abs(d.x), abs(d.y));
    vec2 n = vec2(1.0, 0.0);
    if (big > 0.0) {
        n = d / big;
        n *= inversesqrt(dot(n, n));
    }
    return mat2(n.x, n.y, -n.y, n.x);
}
#endif
// trigfree:end rotation_from_direction

// trigfree:begin basis_from_direction
#ifndef TRIGFREE_BASIS_FROM_DIRECTION
#define TRIGFREE_BASIS_FROM_DIRECTION
// The orthonormal right-handed basis around the unit vector n, as the matrix with columns
// t, b, n (Duff et al. 2017). Continuous except across the plane n.z = 0.
mat3 basis_from_direction(vec3 n)
{
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float k = n.x * n.y * a;
    vec3 t = vec3(1.0 + s * n.x * n.x * a, s * k, -s * n.x);
    vec3 b = vec3(k, s + n.y * n.y * a, -n.y);
    return mat3(t, b, n);
}
#endif
// trigfree:end basis_from_direction

// trigfree:begin angle_between
#ifndef TRIGFREE_ANGLE_BETWEEN
#define TRIGFREE_ANGLE_BETWEEN
// The angle in [0, pi] between a and b, any lengths: atan(|a x b|, a . b), accurate near 0 and
// pi. The 2D form uses the perp-dot.
float angle_between(vec3 a, vec3 b)
{
    return atan(length(cross(a, b)), dot(a, b));
}
float angle_between(vec2 a, vec2 b)
{
    return atan(abs(a.x * b.y - a.y * b.x), dot(a, b));
}
#endif
// trigfree:end angle_between

// trigfree:begin snap4
#ifndef TRIGFREE_SNAP4
#define TRIGFREE_SNAP4
// v snapped to the nearest of the 4 axis directions: the larger of |v.x|, |v.y| wins (ties go
// to x); any non-zero length; v = (0, 0) gives (1, 0), like atan(0, 0) = 0.
vec2 snap4(vec2 v)
{
    return abs(v.x) >= abs(v.y) ? vec2(v.x >= 0.0 ? 1.0 : -1.0, 0.0) : vec2(0.0, v.y >= 0.0 ? 1.0 : -1.0);
}
#endif
// trigfree:end snap4

// trigfree:begin snap8
#ifndef TRIGFREE_SNAP8
#define TRIGFREE_SNAP8
// v snapped to the nearest of the 8 directions at multiples of pi/4, for ANY length, by sign and
// ratio tests: |v.y| <= tan(pi/8) |v.x| is the x axis's sector, |v.x| <= tan(pi/8) |v.y| the y
// axis's, the rest a diagonal. A unit vector whatever the length, like the atan/round/cos/sin
// snap it replaces; v = (0, 0) gives (1, 0), like atan(0, 0) = 0 (signed zeros count as
// positive). A computed tie (|v.y| == tan(pi/8) |v.x| after rounding) goes to the axis. (The grid
// snap round(v * 1.30656296) needs a unit v: normalizing first cost most of its speed.)
vec2 snap8(vec2 v)
{
    vec2 a = abs(v);
    vec2 s = vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0);
    if (a.y <= 0.41421356237309504880 * a.x) return vec2(s.x, 0.0);
    if (a.x <= 0.41421356237309504880 * a.y) return vec2(0.0, s.y);
    return s * 0.70710678118654752;
}
#endif
// trigfree:end snap8
