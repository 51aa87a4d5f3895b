/* Runs every function of trigfree.h (the C API) over the points of an input file and writes
   the results, for tests/test_reference.py. Compiled as C99 with -DREAL=float, or -DREAL=double -DTF_DOUBLE
   (and as C++17 to check the header there too).
   usage: run IN OUT; IN holds a count (double) then 14 doubles per point:
   a[3] b[3] la lb p[2] q[2] r[2]; OUT gets 36 doubles per point (see tests/reference_cases.py). */
#include <stdio.h>
#include <stdlib.h>
#include "trigfree.h"

#ifndef REAL
#define REAL float
#endif

int main(int argc, char** argv)
{
    FILE* in;
    FILE* out;
    double count;
    long n, i;
    int k;
    if (argc != 3) return 2;
    in = fopen(argv[1], "rb");
    out = fopen(argv[2], "wb");
    if (!in || !out || fread(&count, sizeof count, 1, in) != 1) return 2;
    n = (long)count;
    for (i = 0; i < n; ++i) {
        double x[14], y[36];
        REAL a[3], b[3], ua[3], vb[3], p[2], q[2], r[9], qu[4], qg[4], t[3], bb[3], rd[4], s4[2], s8[2];
        REAL ang3, ang2;
        if (fread(x, sizeof x[0], 14, in) != 14) return 2;
        for (k = 0; k < 3; ++k) {
            a[k] = (REAL)x[k];
            b[k] = (REAL)x[3 + k];
            ua[k] = a[k] * (REAL)x[6];
            vb[k] = b[k] * (REAL)x[7];
        }
        p[0] = (REAL)x[8];
        p[1] = (REAL)x[9];
        q[0] = (REAL)x[10];
        q[1] = (REAL)x[11];
#if defined(TF_DOUBLE)
        trigfree_rotation_align_d(a, b, r);
        trigfree_quat_from_to_unit_d(a, b, qu);
        trigfree_quat_from_to_d(ua, vb, qg);
        trigfree_basis_from_direction_d(a, t, bb);
        ang3 = trigfree_angle_between_d(a, b);
        trigfree_rotation_from_direction_d(p, rd);
        ang2 = trigfree_angle_between2_d(p, q);
        s4[0] = (REAL)x[12]; s4[1] = (REAL)x[13]; trigfree_snap4_d(s4);
        s8[0] = (REAL)x[12]; s8[1] = (REAL)x[13]; trigfree_snap8_d(s8);
#else
        trigfree_rotation_align(a, b, r);
        trigfree_quat_from_to_unit(a, b, qu);
        trigfree_quat_from_to(ua, vb, qg);
        trigfree_basis_from_direction(a, t, bb);
        ang3 = trigfree_angle_between(a, b);
        trigfree_rotation_from_direction(p, rd);
        ang2 = trigfree_angle_between2(p, q);
        s4[0] = (REAL)x[12]; s4[1] = (REAL)x[13]; trigfree_snap4(s4);
        s8[0] = (REAL)x[12]; s8[1] = (REAL)x[13]; trigfree_snap8(s8);
#endif
        for (k = 0; k < 9; ++k) y[k] = r[k];
        for (k = 0; k < 4; ++k) y[9 + k] = qu[k];
        for (k = 0; k < 4; ++k) y[13 + k] = qg[k];
        for (k = 0; k < 3; ++k) { /* the basis matrix row by row: columns t, b, n */
            y[17 + 3 * k] = t[k];
            y[18 + 3 * k] = bb[k];
            y[19 + 3 * k] = a[k];
        }
        y[26] = ang3;
        for (k = 0; k < 4; ++k) y[27 + k] = rd[k];
        y[31] = ang2;
        y[32] = s4[0]; y[33] = s4[1];
        y[34] = s8[0]; y[35] = s8[1];
        if (fwrite(y, sizeof y[0], 36, out) != 36) return 2;
    }
    fclose(in);
    return fclose(out) == 0 ? 0 : 2;
}
