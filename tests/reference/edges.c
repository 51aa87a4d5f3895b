/* The documented behaviour of trigfree.h at degenerate inputs; exits non-zero naming the first
   broken promise (tests/test_reference.py). */
#include <math.h>
#include <stdio.h>
#include "trigfree.h"

static int failures = 0;
static void expect(int ok, const char* what)
{
    if (!ok) {
        printf("broken: %s\n", what);
        ++failures;
    }
}

int main(void)
{
    const float z[3] = {0, 0, 1}, mz[3] = {0, 0, -1}, x[3] = {1, 0, 0}, mx[3] = {-1, 0, 0};
    float r[9], q[4], d[2], m[4], t[3], b[3];
    const float zero2[2] = {0, 0}, tiny[2] = {0, 1e-30f}, huge[2] = {3e38f, 3e38f}, zero3[3] = {0, 0, 0};
    int k;
    /* exactly anti-parallel: a half turn (det +1, R from = to), not NaN, not a reflection */
    trigfree_rotation_align(z, mz, r);
    expect(r[8] == -1 && fabsf(r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                               r[2] * (r[3] * r[7] - r[4] * r[6]) - 1) < 1e-6f, "rotation_align(z, -z) is a half turn");
    trigfree_rotation_align(x, mx, r);
    expect(r[0] == -1 && r[3] == 0 && r[6] == 0, "rotation_align(x, -x) maps x to -x");
    trigfree_rotation_align(x, x, r);
    for (k = 0; k < 9; ++k) expect(r[k] == (k % 4 == 0), "rotation_align(x, x) is the identity");
    trigfree_quat_from_to_unit(z, mz, q);
    expect(q[0] == 0 && fabsf(q[1] * q[1] + q[2] * q[2] + q[3] * q[3] - 1) < 1e-6f && q[3] == 0,
           "quat_from_to_unit(z, -z) is a half turn about an axis orthogonal to z");
    trigfree_quat_from_to_unit(x, x, q);
    expect(q[0] == 1 && q[1] == 0 && q[2] == 0 && q[3] == 0, "quat_from_to_unit(x, x) is the identity");
    trigfree_quat_from_to(zero3, x, q);
    expect(isnan(q[0]), "quat_from_to with a zero vector is NaN, as documented");
    /* rotation_from_direction: d = 0 is the identity; tiny and huge lengths are normalized */
    trigfree_rotation_from_direction(zero2, m);
    expect(m[0] == 1 && m[1] == 0 && m[2] == 0 && m[3] == 1, "rotation_from_direction(0, 0) is the identity");
    trigfree_rotation_from_direction(tiny, m);
    expect(m[0] == 0 && m[2] == 1 && m[1] == -1, "rotation_from_direction(0, 1e-30) turns by pi/2");
    trigfree_rotation_from_direction(huge, m);
    expect(fabsf(m[0] - 0.70710678f) < 1e-7f && fabsf(m[2] - 0.70710678f) < 1e-7f, "rotation_from_direction(3e38, 3e38)");
    /* snaps at the origin */
    d[0] = 0; d[1] = 0; trigfree_snap4(d);
    expect(d[0] == 1 && d[1] == 0, "snap4(0, 0) is (1, 0)");
    d[0] = 0; d[1] = 0; trigfree_snap8(d);
    expect(d[0] == 1 && d[1] == 0 && !signbit(d[1]), "snap8(0, 0) is (1, 0), as atan2(0, 0) = 0 gives");
    d[0] = -0.0f; d[1] = 0; trigfree_snap8(d);
    expect(d[0] == -1 && d[1] == 0, "snap8(-0, 0) is (-1, 0), as atan2(0, -0) = pi gives");
    { /* snap8 at any length: lengths 1e-30 and 3e38 give the unit directions */
        const float lengths[3] = {1e-30f, 1.0f, 3e38f};
        for (k = 0; k < 3; ++k) {
            d[0] = -0.9f * lengths[k]; d[1] = 0.3f * lengths[k]; trigfree_snap8(d);
            expect(d[0] == -1 && d[1] == 0, "snap8 of a vector 18.4 deg from -x is -x at any length");
            d[0] = 0.5f * lengths[k]; d[1] = -0.6f * lengths[k]; trigfree_snap8(d);
            expect(d[0] == 0.70710678f && d[1] == -0.70710678f, "snap8 of a vector 50.2 deg below x is the diagonal");
            d[0] = 0.1f * lengths[k]; d[1] = 0.3f * lengths[k]; trigfree_snap8(d);
            expect(d[0] == 0 && d[1] == 1, "snap8 of a vector 71.6 deg from x is y");
        }
    }
    /* a computed tie, |y| == tan(pi/8) |x| in float, goes to the axis */
    d[0] = 1; d[1] = 0.41421356237309504880f; trigfree_snap8(d);
    expect(d[0] == 1 && d[1] == 0, "snap8(1, tan(pi/8)) is (1, 0)");
    d[0] = -0.3f; d[1] = 0.5f; trigfree_snap4(d);
    expect(d[0] == 0 && d[1] == 1, "snap4 of a non-unit vector");
    /* basis at the poles */
    trigfree_basis_from_direction(z, t, b);
    expect(t[0] == 1 && t[1] == 0 && t[2] == 0 && b[0] == 0 && b[1] == 1 && b[2] == 0, "basis_from_direction(z) is x, y");
    trigfree_basis_from_direction(mz, t, b);
    expect(t[0] * b[1] - t[1] * b[0] == -1, "basis_from_direction(-z) is right-handed");
    /* angles */
    expect(trigfree_angle_between(x, mx) == (float)M_PI && trigfree_angle_between(x, x) == 0, "angle_between at 0 and pi");
    return failures;
}
