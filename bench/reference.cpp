// The figures of the reference library against the trigonometric forms it replaces (bench/reference.py
// compiles this with g++ -O2 and reads the JSON it prints). Errors against long double.
//   NT201 rotation_align vs acos + normalize(cross) + the axis-angle matrix (sin, cos)
//   NT202 quat_from_to_unit vs acos + (cos(t/2), sin(t/2) axis); the direct formula with a fixed
//         1e-6 anti-parallel threshold vs the reference near anti-parallel
//   NT302 angle_between vs acos(dot(normalize(a), normalize(b)))
#include "trigfree.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

using LD = long double;

template <class T> struct V { T x, y, z; };
template <class T> static T dot(const V<T>& a, const V<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T> static V<T> cross(const V<T>& a, const V<T>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T> static V<T> normalize(const V<T>& a) { T s = T(1) / std::sqrt(dot(a, a)); return {a.x * s, a.y * s, a.z * s}; }

// --- the naive forms, as code in the wild writes them -----------------------------------------
template <class T> static void naive_align(const V<T>& f, const V<T>& t, T r[9]) {
    const V<T> ax = normalize(cross(f, t));
    const T ang = std::acos(std::min(std::max(dot(f, t), T(-1)), T(1)));
    const T s = std::sin(ang), c = std::cos(ang), ic = T(1) - c;
    r[0] = ax.x * ax.x * ic + c;        r[1] = ax.x * ax.y * ic - s * ax.z; r[2] = ax.x * ax.z * ic + s * ax.y;
    r[3] = ax.y * ax.x * ic + s * ax.z; r[4] = ax.y * ax.y * ic + c;        r[5] = ax.y * ax.z * ic - s * ax.x;
    r[6] = ax.z * ax.x * ic - s * ax.y; r[7] = ax.z * ax.y * ic + s * ax.x; r[8] = ax.z * ax.z * ic + c;
}
template <class T> static void direct_align(const V<T>& f, const V<T>& t, T r[9]) {  // k = 1/(1+c) everywhere
    const V<T> v = cross(f, t);
    const T c = dot(f, t), k = T(1) / (T(1) + c);
    r[0] = v.x * v.x * k + c;   r[1] = v.x * v.y * k - v.z; r[2] = v.x * v.z * k + v.y;
    r[3] = v.y * v.x * k + v.z; r[4] = v.y * v.y * k + c;   r[5] = v.y * v.z * k - v.x;
    r[6] = v.z * v.x * k - v.y; r[7] = v.z * v.y * k + v.x; r[8] = v.z * v.z * k + c;
}
template <class T> static void naive_quat(const V<T>& u, const V<T>& v, T q[4]) {
    const V<T> ax = normalize(cross(u, v));
    const T ang = std::acos(std::min(std::max(dot(u, v), T(-1)), T(1)));
    const T s = std::sin(ang / 2);
    q[0] = std::cos(ang / 2); q[1] = s * ax.x; q[2] = s * ax.y; q[3] = s * ax.z;
}
template <class T> static void threshold_quat(const V<T>& u, const V<T>& v, T q[4], T threshold) {
    const T c = dot(u, v);
    if (T(1) + c < threshold) {  // the common fallback: a half turn about some axis orthogonal to u
        const V<T> p = std::fabs(u.x) > std::fabs(u.z) ? normalize(V<T>{-u.y, u.x, 0}) : normalize(V<T>{0, -u.z, u.y});
        q[0] = 0; q[1] = p.x; q[2] = p.y; q[3] = p.z;
        return;
    }
    const V<T> s = cross(u, v);
    const T n = T(1) / std::sqrt((T(1) + c) * (T(1) + c) + dot(s, s));
    q[0] = (T(1) + c) * n; q[1] = s.x * n; q[2] = s.y * n; q[3] = s.z * n;
}
template <class T> static T naive_angle(const V<T>& a, const V<T>& b) { return std::acos(dot(normalize(a), normalize(b))); }

// --- the reference, through its C API --------------------------------------------------------
static void ref_align(const V<float>& f, const V<float>& t, float r[9]) { trigfree_rotation_align(&f.x, &t.x, r); }
static void ref_align(const V<double>& f, const V<double>& t, double r[9]) { trigfree_rotation_align_d(&f.x, &t.x, r); }
static void ref_quat(const V<float>& u, const V<float>& v, float q[4]) { trigfree_quat_from_to_unit(&u.x, &v.x, q); }
static void ref_quat(const V<double>& u, const V<double>& v, double q[4]) { trigfree_quat_from_to_unit_d(&u.x, &v.x, q); }
static void both_quats(const V<float>& u, const V<float>& v, float qu[4], float qg[4]) {
    trigfree_quat_from_to_unit(&u.x, &v.x, qu);
    trigfree_quat_from_to(&u.x, &v.x, qg);
}
static void both_quats(const V<double>& u, const V<double>& v, double qu[4], double qg[4]) {
    trigfree_quat_from_to_unit_d(&u.x, &v.x, qu);
    trigfree_quat_from_to_d(&u.x, &v.x, qg);
}
static float ref_angle(const V<float>& a, const V<float>& b) { return trigfree_angle_between(&a.x, &b.x); }
static double ref_angle(const V<double>& a, const V<double>& b) { return trigfree_angle_between_d(&a.x, &b.x); }

// --- inputs and truth ------------------------------------------------------------------------
static std::mt19937_64 rng(201);
static V<LD> unit_ld() {
    std::normal_distribution<double> g;
    V<LD> v{g(rng), g(rng), g(rng)};
    LD n = std::sqrt(dot(v, v));
    return {v.x / n, v.y / n, v.z / n};
}
// a unit vector at angle `angle` from a (about a random axis orthogonal to a)
static V<LD> turned(const V<LD>& a, LD angle) {
    V<LD> ax = cross(a, unit_ld());
    LD n = std::sqrt(dot(ax, ax));
    ax = {ax.x / n, ax.y / n, ax.z / n};
    const V<LD> p = cross(ax, a);
    return {a.x * std::cos(angle) + p.x * std::sin(angle), a.y * std::cos(angle) + p.y * std::sin(angle),
            a.z * std::cos(angle) + p.z * std::sin(angle)};
}
template <class T> static V<T> as(const V<LD>& v) { return {T(v.x), T(v.y), T(v.z)}; }
template <class T> static V<LD> wide(const V<T>& v) { return {LD(v.x), LD(v.y), LD(v.z)}; }
static LD log_uniform(LD lo, LD hi) { std::uniform_real_distribution<double> u(std::log10(double(lo)), std::log10(double(hi))); return std::pow(10.0L, LD(u(rng))); }

// The minimal rotation from a to b (unit, long double), row by row; stable for c < 0 too.
static void true_align(const V<LD>& a0, const V<LD>& b0, LD r[9]) {
    const V<LD> a = normalize(a0), b = normalize(b0), v = cross(a, b);
    const LD c = dot(a, b), s = std::sqrt(dot(v, v));
    const V<LD> w = {v.x / s, v.y / s, v.z / s};
    const LD ic = 1 - c;
    r[0] = w.x * w.x * ic + c;   r[1] = w.x * w.y * ic - v.z; r[2] = w.x * w.z * ic + v.y;
    r[3] = w.y * w.x * ic + v.z; r[4] = w.y * w.y * ic + c;   r[5] = w.y * w.z * ic - v.x;
    r[6] = w.z * w.x * ic - v.y; r[7] = w.z * w.y * ic + v.x; r[8] = w.z * w.z * ic + c;
}
template <class T> static LD orthogonality(const T r[9]) {  // max |R^T R - I|
    LD worst = 0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            LD s = 0;
            for (int k = 0; k < 3; ++k) s += LD(r[3 * k + i]) * LD(r[3 * k + j]);
            worst = std::max(worst, std::fabs(s - (i == j)));
        }
    return std::isnan(double(worst)) ? LD(INFINITY) : worst;
}
template <class T> static LD det(const T r[9]) {
    return LD(r[0]) * (LD(r[4]) * r[8] - LD(r[5]) * r[7]) - LD(r[1]) * (LD(r[3]) * r[8] - LD(r[5]) * r[6]) +
           LD(r[2]) * (LD(r[3]) * r[7] - LD(r[4]) * r[6]);
}
// the angle (rad) between q applied to u and v
template <class T> static LD quat_miss(const T q[4], const V<LD>& u, const V<LD>& v) {
    const LD n = std::sqrt(LD(q[0]) * q[0] + LD(q[1]) * q[1] + LD(q[2]) * q[2] + LD(q[3]) * q[3]);
    const V<LD> x{q[1] / n, q[2] / n, q[3] / n};
    const LD w = q[0] / n;
    const V<LD> t2 = cross(x, u), t{2 * t2.x, 2 * t2.y, 2 * t2.z}, xt = cross(x, t);
    const V<LD> r{u.x + w * t.x + xt.x, u.y + w * t.y + xt.y, u.z + w * t.z + xt.z};
    const V<LD> m = cross(r, v);
    return std::atan2(std::sqrt(dot(m, m)), dot(r, v));
}

template <class T> struct Pairs { std::vector<V<T>> a, b; std::vector<V<LD>> wa, wb; };
// unit pairs: `kind` 0 random, 1 near parallel, 2 near anti-parallel (angle from the pole in [lo, hi])
template <class T> static Pairs<T> pairs(int n, int kind, LD lo = 0, LD hi = 0) {
    Pairs<T> p;
    for (int i = 0; i < n; ++i) {
        const V<LD> a = unit_ld();
        V<LD> b = kind == 0 ? unit_ld() : turned(a, log_uniform(lo, hi));
        if (kind == 2) b = {-b.x, -b.y, -b.z};
        p.a.push_back(normalize(as<T>(a)));
        p.b.push_back(normalize(as<T>(b)));
        p.wa.push_back(wide(p.a.back()));
        p.wb.push_back(wide(p.b.back()));
    }
    return p;
}

template <class F> static double seconds(F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
static double median(std::vector<double> v) { std::sort(v.begin(), v.end()); return v[v.size() / 2]; }
static volatile double sink;

static double least(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

// ns per call of naive, rewrite and the direct formula (no anti-parallel handling) over the same
// random pairs, in interleaved rounds: medians (and minimums, less sensitive to a shared machine).
template <class T, class N, class R, class D>
static void timing(const char* name, int n, int rounds, N naive, R rewrite, D direct) {
    const Pairs<T> p = pairs<T>(n, 0);
    std::vector<double> tn, tr, td;
    for (int k = 0; k < rounds; ++k) {
        tn.push_back(seconds([&] { double s = 0; for (int i = 0; i < n; ++i) s += naive(p.a[i], p.b[i]); sink = s; }));
        tr.push_back(seconds([&] { double s = 0; for (int i = 0; i < n; ++i) s += rewrite(p.a[i], p.b[i]); sink = s; }));
        td.push_back(seconds([&] { double s = 0; for (int i = 0; i < n; ++i) s += direct(p.a[i], p.b[i]); sink = s; }));
    }
    std::printf("\"%s\": {\"naive_ns\": %.4g, \"rewrite_ns\": %.4g, \"direct_ns\": %.4g, \"ratio\": %.4g, "
                "\"ratio_direct\": %.4g, \"ratio_min\": %.4g, \"ratio_direct_min\": %.4g},\n",
                name, median(tn) * 1e9 / n, median(tr) * 1e9 / n, median(td) * 1e9 / n, median(tn) / median(tr),
                median(tn) / median(td), least(tn) / least(tr), least(tn) / least(td));
}
template <class T> static void direct_quat(const V<T>& u, const V<T>& v, T q[4]) {  // normalize(1 + c, s), no fallback
    const V<T> s = cross(u, v);
    const T w = T(1) + dot(u, v), n = T(1) / std::sqrt(w * w + dot(s, s));
    q[0] = w * n; q[1] = s.x * n; q[2] = s.y * n; q[3] = s.z * n;
}

template <class T> static void figures(const char* type, int n, int rounds) {
    const LD eps = std::numeric_limits<T>::epsilon();
    std::printf("\"%s\": {\n", type);
    // NT201 speed: all nine entries summed so nothing is optimized away
    timing<T>("align_speed", n, rounds,
              [](const V<T>& a, const V<T>& b) { T r[9]; naive_align(a, b, r); return double(r[0] + r[4] + r[8] + r[1] + r[5]); },
              [](const V<T>& a, const V<T>& b) { T r[9]; ref_align(a, b, r); return double(r[0] + r[4] + r[8] + r[1] + r[5]); },
              [](const V<T>& a, const V<T>& b) { T r[9]; direct_align(a, b, r); return double(r[0] + r[4] + r[8] + r[1] + r[5]); });
    timing<T>("quat_speed", n, rounds,
              [](const V<T>& a, const V<T>& b) { T q[4]; naive_quat(a, b, q); return double(q[0] + q[1] + q[2] + q[3]); },
              [](const V<T>& a, const V<T>& b) { T q[4]; ref_quat(a, b, q); return double(q[0] + q[1] + q[2] + q[3]); },
              [](const V<T>& a, const V<T>& b) { T q[4]; direct_quat(a, b, q); return double(q[0] + q[1] + q[2] + q[3]); });
    timing<T>("angle_speed", n, rounds, [](const V<T>& a, const V<T>& b) { return double(naive_angle(a, b)); },
              [](const V<T>& a, const V<T>& b) { return double(ref_angle(a, b)); },
              [](const V<T>& a, const V<T>& b) {  // Kahan's form, for the catalog's remark
                  const V<T> na = normalize(a), nb = normalize(b);
                  const V<T> d{na.x - nb.x, na.y - nb.y, na.z - nb.z}, e{na.x + nb.x, na.y + nb.y, na.z + nb.z};
                  return double(T(2) * std::atan2(std::sqrt(dot(d, d)), std::sqrt(dot(e, e))));
              });
    // NT201 error near parallel (angles 1e-6 .. 1e-2): max entry error against the minimal rotation
    {
        const Pairs<T> p = pairs<T>(n / 4, 1, 1e-6L, 1e-2L);
        LD en = 0, er = 0, ed = 0;
        for (size_t i = 0; i < p.a.size(); ++i) {
            T rn[9], rr[9], rd[9];
            LD rt[9];
            naive_align(p.a[i], p.b[i], rn);
            ref_align(p.a[i], p.b[i], rr);
            direct_align(p.a[i], p.b[i], rd);
            true_align(p.wa[i], p.wb[i], rt);
            for (int k = 0; k < 9; ++k) {
                en = std::max(en, std::fabs(rn[k] - rt[k]));
                er = std::max(er, std::fabs(rr[k] - rt[k]));
                ed = std::max(ed, std::fabs(rd[k] - rt[k]));
            }
        }
        std::printf("\"align_near_parallel_eps\": {\"naive\": %.4Lg, \"rewrite\": %.4Lg, \"direct\": %.4Lg},\n",
                    en / eps, er / eps, ed / eps);
    }
    // NT201 near anti-parallel (pi - angle in 1e-8 .. 1e-1, and exactly anti-parallel):
    // orthogonality and det of the direct formula vs the reference
    {
        Pairs<T> p = pairs<T>(n / 4, 2, 1e-8L, 1e-1L);
        for (int i = 0; i < 64; ++i) { p.a.push_back(p.a[i]); p.b.push_back({-p.a[i].x, -p.a[i].y, -p.a[i].z}); }
        LD od = 0, orf = 0, dd = 0, dr = 0;
        long nan_direct = 0, reflections = 0;
        for (size_t i = 0; i < p.a.size(); ++i) {
            T rd[9], rr[9];
            direct_align(p.a[i], p.b[i], rd);
            ref_align(p.a[i], p.b[i], rr);
            const LD o = orthogonality(rd), d = det(rd);
            if (!std::isfinite(double(o))) ++nan_direct;
            else { od = std::max(od, o); dd = std::max(dd, std::fabs(d - 1)); if (d < 0) ++reflections; }
            orf = std::max(orf, orthogonality(rr));
            dr = std::max(dr, std::fabs(det(rr) - 1));
        }
        std::printf("\"align_near_antiparallel\": {\"points\": %zu, \"direct_nan\": %ld, \"direct_reflections\": %ld, "
                    "\"direct_orthogonality_eps\": %.4Lg, \"direct_det_eps\": %.4Lg, \"rewrite_orthogonality_eps\": %.4Lg, "
                    "\"rewrite_det_eps\": %.4Lg},\n", p.a.size(), nan_direct, reflections, od / eps, dd / eps, orf / eps, dr / eps);
    }
    // NT202 near anti-parallel (pi - angle in 1e-5 .. 1e-2): how far q*u lands from v (rad)
    {
        const Pairs<T> p = pairs<T>(n / 4, 2, 1e-5L, 1e-2L);
        LD ef = 0, er = 0, en = 0, ee = 0;
        for (size_t i = 0; i < p.a.size(); ++i) {
            T qf[4], qr[4], qn[4], qe[4];
            threshold_quat(p.a[i], p.b[i], qf, T(1e-6));
            threshold_quat(p.a[i], p.b[i], qe, std::numeric_limits<T>::epsilon());
            ee = std::max(ee, quat_miss(qe, p.wa[i], p.wb[i]));
            ref_quat(p.a[i], p.b[i], qr);
            naive_quat(p.a[i], p.b[i], qn);
            ef = std::max(ef, quat_miss(qf, p.wa[i], p.wb[i]));
            er = std::max(er, quat_miss(qr, p.wa[i], p.wb[i]));
            en = std::max(en, quat_miss(qn, p.wa[i], p.wb[i]));
        }
        std::printf("\"quat_near_antiparallel_rad\": {\"fixed_1e-6\": %.4Lg, \"threshold_eps\": %.4Lg, \"rewrite\": %.4Lg, "
                    "\"rewrite_eps\": %.4Lg, \"naive_acos\": %.4Lg},\n", ef, ee, er, er / eps, en);
    }
    // NT202 precondition: quat_from_to_unit fed vectors of length 1/4 .. 4 (random directions)
    {
        const Pairs<T> p = pairs<T>(n / 4, 0);
        LD eu = 0, eg = 0;
        std::uniform_real_distribution<double> len(std::log(0.25), std::log(4.0));
        for (size_t i = 0; i < p.a.size(); ++i) {
            const T la = T(std::exp(len(rng))), lb = T(std::exp(len(rng)));
            const V<T> u{p.a[i].x * la, p.a[i].y * la, p.a[i].z * la}, v{p.b[i].x * lb, p.b[i].y * lb, p.b[i].z * lb};
            T qu[4], qg[4];
            both_quats(u, v, qu, qg);
            eu = std::max(eu, quat_miss(qu, normalize(wide(u)), normalize(wide(v))));
            eg = std::max(eg, quat_miss(qg, normalize(wide(u)), normalize(wide(v))));
        }
        std::printf("\"quat_non_unit_rad\": {\"unit_version\": %.4Lg, \"general_version\": %.4Lg, \"general_eps\": %.4Lg},\n",
                    eu, eg, eg / eps);
    }
    // NT302 accuracy near 0 and near pi (angles 1e-6 .. 1e-2 from the pole), absolute rad
    for (int kind = 1; kind <= 2; ++kind) {
        const Pairs<T> p = pairs<T>(n / 4, kind, 1e-6L, 1e-2L);
        LD en = 0, er = 0;
        for (size_t i = 0; i < p.a.size(); ++i) {
            const V<LD> m = cross(p.wa[i], p.wb[i]);
            const LD truth = std::atan2(std::sqrt(dot(m, m)), dot(p.wa[i], p.wb[i]));
            en = std::max(en, std::fabs(naive_angle(p.a[i], p.b[i]) - truth));
            er = std::max(er, std::fabs(ref_angle(p.a[i], p.b[i]) - truth));
        }
        std::printf("\"angle_near_%s_rad\": {\"naive\": %.4Lg, \"rewrite\": %.4Lg}%s\n", kind == 1 ? "0" : "pi", en, er,
                    kind == 1 ? "," : "");
    }
    std::printf("}");
}

int main(int argc, char** argv) {
    const int n = argc > 1 ? std::atoi(argv[1]) : 200000;
    const int rounds = argc > 2 ? std::atoi(argv[2]) : 9;
    std::printf("{\n");
    figures<float>("float", n, rounds);
    std::printf(",\n");
    figures<double>("double", n, rounds);
    std::printf("\n}\n");
    return 0;
}
