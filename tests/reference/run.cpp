// Runs every function of trigfree.h through its C++ interface over the points of an input file
// (same files as run.c), for tests/test_reference.py. -DREAL=float|double and one of
// -DTF_PLAIN (the generic templates over our own structs), -DTF_GLM, -DTF_EIGEN (the overloads;
// glm / Eigen are included BEFORE trigfree.h, as the header asks). Prints the number of
// disagreements between variants that must agree exactly (_rows vs _cols, _wxyz vs _xyzw,
// the overloads vs the C core).
#if defined(TF_GLM)
#include <glm/glm.hpp>
#elif defined(TF_EIGEN)
#include <Eigen/Core>
#endif
#include "trigfree.h"
#include <cstdio>

#ifndef REAL
#define REAL float
#endif
using real = REAL;

struct V3 { real x, y, z; };
struct V2 { real x, y; };
struct Rows3 { real m[3][3]; };       // m[row][col], filled row by row
struct Cols3 { real c[3][3]; };       // c[col][row], filled column by column
struct Rows2 { real m[2][2]; };
struct Cols2 { real c[2][2]; };
struct Wxyz { real w, x, y, z; };
struct Xyzw { real x, y, z, w; };

static long mismatches = 0;
static void same(double a, double b) { if (!(a == b)) ++mismatches; }

int main(int argc, char** argv) {
    if (argc != 3) return 2;
    std::FILE* in = std::fopen(argv[1], "rb");
    std::FILE* out = std::fopen(argv[2], "wb");
    double count;
    if (!in || !out || std::fread(&count, sizeof count, 1, in) != 1) return 2;
    for (long i = 0; i < long(count); ++i) {
        double x[14], y[36];
        if (std::fread(x, sizeof x[0], 14, in) != 14) return 2;
        const real a[3] = {real(x[0]), real(x[1]), real(x[2])}, b[3] = {real(x[3]), real(x[4]), real(x[5])};
        const real p[2] = {real(x[8]), real(x[9])}, q[2] = {real(x[10]), real(x[11])};
        const real rs[2] = {real(x[12]), real(x[13])};  // the snaps' input: any length
        const real la = real(x[6]), lb = real(x[7]);
        // The C core, the reference every C++ form must reproduce bit for bit.
        real r[9], qu[4], qg[4], t[3], bb[3], rd[4], s4[2] = {rs[0], rs[1]}, s8[2] = {rs[0], rs[1]};
        const real ua[3] = {a[0] * la, a[1] * la, a[2] * la}, vb[3] = {b[0] * lb, b[1] * lb, b[2] * lb};
        trigfree::detail::rotation_align(a, b, r);
        trigfree::detail::quat_from_to_unit(a, b, qu);
        trigfree::detail::quat_from_to(ua, vb, qg);
        trigfree::detail::basis_from_direction(a, t, bb);
        trigfree::detail::rotation_from_direction(p, rd);
        trigfree::detail::snap4(s4);
        trigfree::detail::snap8(s8);
        real ang3, ang2;
#if defined(TF_PLAIN)
        const V3 A{a[0], a[1], a[2]}, B{b[0], b[1], b[2]}, UA{ua[0], ua[1], ua[2]}, VB{vb[0], vb[1], vb[2]};
        const V2 P{p[0], p[1]}, Q{q[0], q[1]}, RS{rs[0], rs[1]};
        const Rows3 R = trigfree::rotation_align_rows<Rows3>(A, B);
        const Cols3 C = trigfree::rotation_align_cols<Cols3>(A, B);
        const Wxyz QU = trigfree::quat_from_to_unit_wxyz<Wxyz>(A, B);
        const Xyzw QU2 = trigfree::quat_from_to_unit_xyzw<Xyzw>(A, B);
        const Wxyz QG = trigfree::quat_from_to_wxyz<Wxyz>(UA, VB);
        const Xyzw QG2 = trigfree::quat_from_to_xyzw<Xyzw>(UA, VB);
        const Rows3 BR = trigfree::basis_from_direction_rows<Rows3>(A);
        const Cols3 BC = trigfree::basis_from_direction_cols<Cols3>(A);
        V3 T{}, BB{};
        trigfree::basis_from_direction(A, T, BB);
        const Rows2 D = trigfree::rotation_from_direction_rows<Rows2>(P);
        const Cols2 DC = trigfree::rotation_from_direction_cols<Cols2>(P);
        ang3 = trigfree::angle_between(A, B);
        ang2 = trigfree::angle_between(P, Q);
        const V2 S4 = trigfree::snap4(RS), S8 = trigfree::snap8(RS);
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 3; ++j) {
                same(R.m[k][j], r[3 * k + j]);
                same(C.c[j][k], r[3 * k + j]);
                same(BC.c[j][k], BR.m[k][j]);
            }
        for (int k = 0; k < 3; ++k) {
            same(BR.m[k][0], t[k]);
            same(BR.m[k][1], bb[k]);
            same(BR.m[k][2], a[k]);
        }
        same(T.x, t[0]); same(T.y, t[1]); same(T.z, t[2]);
        same(BB.x, bb[0]); same(BB.y, bb[1]); same(BB.z, bb[2]);
        const real qus[4] = {QU.w, QU.x, QU.y, QU.z}, qu2[4] = {QU2.w, QU2.x, QU2.y, QU2.z};
        const real qgs[4] = {QG.w, QG.x, QG.y, QG.z}, qg2[4] = {QG2.w, QG2.x, QG2.y, QG2.z};
        for (int k = 0; k < 4; ++k) {
            same(qus[k], qu[k]); same(qu2[k], qu[k]); same(qgs[k], qg[k]); same(qg2[k], qg[k]);
        }
        for (int k = 0; k < 2; ++k)
            for (int j = 0; j < 2; ++j) { same(D.m[k][j], rd[2 * k + j]); same(DC.c[j][k], rd[2 * k + j]); }
        same(S4.x, s4[0]); same(S4.y, s4[1]); same(S8.x, s8[0]); same(S8.y, s8[1]);
#elif defined(TF_GLM)
        using gv3 = glm::vec<3, real>;
        using gv2 = glm::vec<2, real>;
        const gv3 A(a[0], a[1], a[2]), B(b[0], b[1], b[2]), UA(ua[0], ua[1], ua[2]), VB(vb[0], vb[1], vb[2]);
        const gv2 P(p[0], p[1]), Q(q[0], q[1]), RS(rs[0], rs[1]);
        const auto R = trigfree::rotation_align(A, B);
        const gv3 RA = R * A;  // glm: column vectors, m * v
        const auto QU = trigfree::quat_from_to_unit(A, B);
        const auto QG = trigfree::quat_from_to(UA, VB);
        const auto BM = trigfree::basis_from_direction(A);
        const auto D = trigfree::rotation_from_direction(P);
        ang3 = trigfree::angle_between(A, B);
        ang2 = trigfree::angle_between(P, Q);
        const gv2 S4 = trigfree::snap4(RS), S8 = trigfree::snap8(RS);
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 3; ++j) same(R[j][k], r[3 * k + j]);  // glm: m[column][row]
        for (int k = 0; k < 3; ++k) {
            same(BM[0][k], t[k]); same(BM[1][k], bb[k]); same(BM[2][k], a[k]);
        }
        const real qus[4] = {QU.w, QU.x, QU.y, QU.z}, qgs[4] = {QG.w, QG.x, QG.y, QG.z};
        for (int k = 0; k < 4; ++k) { same(qus[k], qu[k]); same(qgs[k], qg[k]); }
        for (int k = 0; k < 2; ++k)
            for (int j = 0; j < 2; ++j) same(D[j][k], rd[2 * k + j]);
        same(S4.x, s4[0]); same(S4.y, s4[1]); same(S8.x, s8[0]); same(S8.y, s8[1]);
        // glm's own product applies R as the rotation: R * a is the column of row sums of r.
        for (int k = 0; k < 3; ++k) same(RA[k], real(r[3 * k] * a[0] + r[3 * k + 1] * a[1]) + r[3 * k + 2] * a[2]);
#elif defined(TF_EIGEN)
        using E3 = Eigen::Matrix<real, 3, 1>;
        using E2 = Eigen::Matrix<real, 2, 1>;
        const E3 A(a[0], a[1], a[2]), B(b[0], b[1], b[2]), UA(ua[0], ua[1], ua[2]), VB(vb[0], vb[1], vb[2]);
        const E2 P(p[0], p[1]), Q(q[0], q[1]), RS(rs[0], rs[1]);
        const auto R = trigfree::rotation_align(A, B);
        const auto QU = trigfree::quat_from_to_unit(A, B);
        const auto QG = trigfree::quat_from_to(UA, VB);
        const auto BM = trigfree::basis_from_direction(A);
        const auto D = trigfree::rotation_from_direction(P);
        ang3 = trigfree::angle_between(A, B);
        ang2 = trigfree::angle_between(P, Q);
        const E2 S4 = trigfree::snap4(RS), S8 = trigfree::snap8(RS);
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 3; ++j) same(R(k, j), r[3 * k + j]);  // Eigen: m(row, col)
        for (int k = 0; k < 3; ++k) {
            same(BM(k, 0), t[k]); same(BM(k, 1), bb[k]); same(BM(k, 2), a[k]);
        }
        const real qus[4] = {QU.w(), QU.x(), QU.y(), QU.z()}, qgs[4] = {QG.w(), QG.x(), QG.y(), QG.z()};
        for (int k = 0; k < 4; ++k) { same(qus[k], qu[k]); same(qgs[k], qg[k]); }
        for (int k = 0; k < 2; ++k)
            for (int j = 0; j < 2; ++j) same(D(k, j), rd[2 * k + j]);
        same(S4.x(), s4[0]); same(S4.y(), s4[1]); same(S8.x(), s8[0]); same(S8.y(), s8[1]);
#endif
        for (int k = 0; k < 9; ++k) y[k] = r[k];
        for (int k = 0; k < 4; ++k) { y[9 + k] = qu[k]; y[13 + k] = qg[k]; }
        for (int k = 0; k < 3; ++k) { y[17 + 3 * k] = t[k]; y[18 + 3 * k] = bb[k]; y[19 + 3 * k] = a[k]; }
        y[26] = ang3;
        for (int k = 0; k < 4; ++k) y[27 + k] = rd[k];
        y[31] = ang2;
        y[32] = s4[0]; y[33] = s4[1]; y[34] = s8[0]; y[35] = s8[1];
        if (std::fwrite(y, sizeof y[0], 36, out) != 36) return 2;
    }
    std::fclose(in);
    std::printf("mismatches %ld\n", mismatches);
    return std::fclose(out) == 0 ? 0 : 2;
}
