// Per-operation soundness property tests of the rAA library (runtime/raa.c, contract in isf/raa.h).
//
// For every operation: random operands (affine forms sharing the cell symbols eu, ev, et, each with its
// own private ek), the rAA result's range [lo, hi], and many sample points of the symbols (every corner
// plus random interior points plus points aimed at the op's critical values).  At each sample the value
// the point kernel computes (the reference semantics below, written exactly as the point kernel computes
// them) must lie in [lo, hi], and also in the result's affine form evaluated at the same eu, ev, et (with
// some ek in [-1, 1]); boolean results must be tri-states and the sampled 0/1 must lie in [c-k, c+k].
// Also: top / NaN / inf handling, and a few tightness sanity checks ([tightness]).
//
// Operands passed to an op have k inflated to cover the rounding of this test's own sample construction
// (see inflate()); nothing else is tolerated.
//
// Fixed seeds (one per TEST_CASE); ISF_PROPERTY_SCALE=<n> multiplies the number of cases.
// ISF_PROPERTY_REPORT=1 prints, per op, how wide the ranges are compared with the sampled spread.
#include <catch2/catch.hpp>

#include "isf/raa.h"

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace {

constexpr double kU = 0x1p-53;
constexpr double kInf = INFINITY;
constexpr int kCases = 8000; // per op, times ISF_PROPERTY_SCALE
constexpr double kPi = 3.141592653589793;

int property_scale() {
    static const int s = [] {
        const char *e = std::getenv("ISF_PROPERTY_SCALE");
        int v = e ? std::atoi(e) : 1;
        return v < 1 ? 1 : v;
    }();
    return s;
}
bool want_report() {
    static const bool r = [] {
        const char *e = std::getenv("ISF_PROPERTY_REPORT");
        return e && *e && *e != '0';
    }();
    return r;
}

// ------------------------------------------------------------------------------------------------
// Point semantics: exactly what the point kernel computes.

namespace pt {
double add(double a, double b) { return a + b; }
double sub(double a, double b) { return a - b; }
double mul(double a, double b) { return a * b; }
double div(double a, double b) { return a / b; }
double neg(double a) { return -a; }
double square(double x) { return x * x; }
double scale(double x, double c) { return x * c; }
double divc(double x, double c) { return x / c; }
double recip(double x) { return 1.0 / x; }
double powi(double x, int n) {
    // binary powering over the bits of |n|, low bit first; n < 0: 1 / x^|n|
    unsigned un = n < 0 ? 0u - static_cast<unsigned>(n) : static_cast<unsigned>(n);
    double r = 1.0, s = x;
    while (un) {
        if (un & 1u) r = r * s;
        un >>= 1;
        if (un) s = s * s;
    }
    return n < 0 ? 1.0 / r : r;
}
// The language's pow (compiler/point_ops.hpp): C's pow, except that a negative base with a non-integer
// exponent counts as 0 (so an integer exponent keeps the sign of a negative base).
double pow(double x, double y) { return std::pow((x < 0 && std::floor(y) != y) ? 0.0 : x, y); }
double sqrt(double x) { return x < 0 ? 0.0 : std::sqrt(x); }
double log(double x) { return x < DBL_MIN ? std::log(DBL_MIN) : std::log(x); }
double exp(double x) { return std::exp(x); }
double sin(double x) { return std::sin(x); }
double cos(double x) { return std::cos(x); }
double abs(double x) { return std::fabs(x); }
double floor(double x) { return std::floor(x); }
double fract(double x) { return x - std::floor(x); }
double min(double a, double b) { return (b < a || std::isnan(a)) ? b : a; }
double max(double a, double b) { return (b > a || std::isnan(a)) ? b : a; }
double cmp(int which, double a, double b) {
    switch (which) {
    case 0: return a < b ? 1.0 : 0.0;
    case 1: return a <= b ? 1.0 : 0.0;
    case 2: return a > b ? 1.0 : 0.0;
    case 3: return a >= b ? 1.0 : 0.0;
    case 4: return a == b ? 1.0 : 0.0;
    default: return a != b ? 1.0 : 0.0;
    }
}
double land(double a, double b) { return (a != 0.0 && b != 0.0) ? 1.0 : 0.0; }
double lor(double a, double b) { return (a != 0.0 || b != 0.0) ? 1.0 : 0.0; }
double lnot(double a) { return a != 0.0 ? 0.0 : 1.0; }
double select(double c, double a, double b) { return c != 0.0 ? a : b; }
} // namespace pt

using RaaBin = void (*)(isf_raa *, const isf_raa *, const isf_raa *);
using RaaUn = void (*)(isf_raa *, const isf_raa *);
const RaaBin kCmp[6] = {isf_raa_lt, isf_raa_le, isf_raa_gt, isf_raa_ge, isf_raa_eq, isf_raa_ne};
const char *const kCmpName[6] = {"lt", "le", "gt", "ge", "eq", "ne"};

// ------------------------------------------------------------------------------------------------
// Random operands.

struct Rng {
    std::mt19937_64 g;
    explicit Rng(uint64_t seed) : g(seed) {}
    double uni() { return static_cast<double>(g() >> 11) * 0x1p-53; } // [0, 1)
    double uni(double a, double b) { return a + (b - a) * uni(); }
    double sym() { return uni(-1.0, 1.0); }
    bool coin(double p = 0.5) { return uni() < p; }
    int pick(int n) { return static_cast<int>(g() % static_cast<uint64_t>(n)); }
    double sign() { return coin() ? 1.0 : -1.0; }
    double logu(double e10lo, double e10hi) { return std::pow(10.0, uni(e10lo, e10hi)); }
};

isf_raa exact(double c) { return isf_raa{c, 0.0, 0.0, 0.0, 0.0, c, c}; }
double rad_of(const isf_raa &x) { return std::fabs(x.u) + std::fabs(x.v) + std::fabs(x.t) + x.k; }

// Centre over many magnitudes: 0, tiny, ordinary, huge, integers, both signs.
double centre(Rng &r) {
    switch (r.pick(14)) {
    case 0: return 0.0;
    case 1: return r.sign() * r.logu(-308, -290);
    case 2: return r.sign() * 1e-300;
    case 3:
    case 4:
    case 5: return r.sign() * r.logu(-3, 3);
    case 6: return r.sign() * r.logu(100, 150);
    case 7: return r.sign() * 1e150;
    case 8: return r.sign() * r.logu(-150, 150);
    case 9: return r.sign() * static_cast<double>(r.pick(21));
    case 10: return r.sign() * r.logu(3, 8);
    case 11: return r.sign() * (static_cast<double>(r.pick(100)) + 0.5);
    default: return r.uni(-2.0, 2.0);
    }
}

// Cell radius: log-uniform in [1e-9, 1e3], sometimes relative to |c|; now and then only a few ulps of c
// (where the rules' rounding margins, not their approximation error, decide).
double radius(Rng &r, double c) {
    if (r.coin(0.08)) return c != 0.0 ? std::fabs(c) * r.logu(-16.5, -13) : r.logu(-320, -300);
    double rr = r.logu(-9, 3);
    if (c != 0.0 && r.coin()) rr *= std::fabs(c);
    return rr;
}

// Splits rad among u, v, t (random signs) and k >= 0; some parts exactly zero.
isf_raa form(Rng &r, double c, double rad) {
    isf_raa x = exact(c);
    if (!(rad > 0.0)) return x;
    double w[4], s = 0.0;
    for (double &wi : w) {
        wi = r.coin(0.25) ? 0.0 : r.uni(0.01, 1.0);
        s += wi;
    }
    if (s == 0.0) {
        w[r.pick(4)] = 1.0;
        s = 1.0;
    }
    x.u = r.sign() * rad * (w[0] / s);
    x.v = r.sign() * rad * (w[1] / s);
    x.t = r.sign() * rad * (w[2] / s);
    x.k = rad * (w[3] / s);
    return x;
}

isf_raa value(Rng &r) {
    double c = centre(r);
    if (r.coin(0.1)) return exact(c);
    return form(r, c, radius(r, c));
}

// A value that straddles (or nearly straddles) zero.
isf_raa around_zero(Rng &r) {
    double rad = r.coin(0.1) ? r.logu(-305, -295) : r.logu(-9, 3);
    double c = r.sym() * rad * 1.5;
    if (r.coin(0.1)) c = 0.0;
    return form(r, c, rad);
}

// A value just off zero (either sign): recip, log and sqrt edges.
isf_raa near_zero(Rng &r) {
    double rad = r.coin(0.1) ? r.logu(-305, -295) : r.logu(-9, 3);
    double c = r.sign() * rad * r.uni(0.5, 3.0);
    return form(r, c, rad);
}

// A second operand related to x: a copy, the centre as a constant, an overlapping shifted copy, ...
isf_raa related(Rng &r, const isf_raa &x) {
    double R = rad_of(x);
    switch (r.pick(7)) {
    case 0: return value(r);
    case 1: return x;
    case 2: return exact(r.coin() ? x.c : std::nextafter(x.c, r.coin() ? kInf : -kInf));
    case 3: {
        isf_raa y = x;
        y.c = x.c + r.sym() * 2.0 * R;
        y.u = x.u * (1.0 + 0.5 * r.sym());
        y.v = r.coin(0.3) ? 0.0 : x.v * (1.0 + 0.5 * r.sym());
        y.t = r.coin(0.3) ? -x.t : x.t;
        y.k = r.coin(0.3) ? 0.0 : x.k * r.uni(0.0, 2.0);
        return y;
    }
    case 4: {
        double rr = R > 0.0 ? R * r.logu(-2, 1) : radius(r, x.c);
        return form(r, x.c + r.sym() * 3.0 * rr, rr);
    }
    case 5: {
        double c = x.c * (1.0 + r.sym() * 1e-3);
        return form(r, c, radius(r, c));
    }
    default: return around_zero(r);
    }
}

// A value whose range may cross an integer (floor, fract).
isf_raa near_integer(Rng &r) {
    static const double big[] = {0x1p52, 0x1p53, 1e16, 1e300, 4503599627370495.0};
    double n;
    switch (r.pick(5)) {
    case 0: n = static_cast<double>(r.pick(11)); break;
    case 1: n = static_cast<double>(r.pick(100000)); break;
    case 2: n = big[r.pick(5)]; break;
    default: n = std::floor(r.logu(-1, 8));
    }
    n *= r.sign();
    if (r.coin(0.1)) return exact(r.coin() ? n : n + r.sym() * 0.5);
    double rad = r.coin(0.7) ? r.logu(-9, 0.3) : r.logu(-18, -9) * std::max(1.0, std::fabs(n));
    if (r.coin(0.2)) rad = std::fabs(n) * r.logu(-17, -14); // a few ulps of n
    return form(r, n + r.sym() * 1.5 * rad, rad);
}

// ------------------------------------------------------------------------------------------------
// Sampling and checking.

// The operands passed to the op: k inflated to cover ONLY the rounding of this test's own sample
// construction c + u*eu + v*ev + t*et + k*ek in double (5 products and sums of terms bounded by
// |c|, |u|, |v|, |t|, k: at most ~5U of their sum, plus underflow): k += 8*2^-53*(|c|+|u|+|v|+|t|+k)
// + 1e-300.  An exact operand (all coefficients 0) samples to c with no rounding and is passed as is,
// so that the ops' exact paths are exercised.
// The hull of a passed operand is its affine range (isf_raa_make), unless the case narrows it (hulls
// below).
isf_raa inflate(const isf_raa &x) {
    isf_raa y = x;
    if (x.u == 0.0 && x.v == 0.0 && x.t == 0.0 && x.k == 0.0 && std::isfinite(x.c)) {
        y.lo = y.hi = x.c;
        return y;
    }
    double m = std::fabs(x.c) + std::fabs(x.u) + std::fabs(x.v) + std::fabs(x.t) + x.k;
    if (std::isfinite(m)) y.k = x.k + 8.0 * kU * m + 1e-300;
    isf_raa_make(&y, y.c, y.u, y.v, y.t, y.k);
    return y;
}

double eval(const isf_raa &x, double eu, double ev, double et, double ek) {
    return x.c + x.u * eu + x.v * ev + x.t * et + x.k * ek;
}

struct Case {
    int nops = 1;
    isf_raa op[4]{};
    double p = 0.0; // scale / divc constant
    int n = 0;      // powi exponent; comparison selector
    int m = 0;      // second comparison selector
};

enum class Kind { Value, Bool };

std::string hexf(double d) {
    char b[64];
    std::snprintf(b, sizeof b, "%a", d);
    return b;
}
std::string fmt(const isf_raa &x) {
    char b[400];
    std::snprintf(b, sizeof b, "{c=%a, u=%a, v=%a, t=%a, k=%a, hull [%a, %a]}", x.c, x.u, x.v, x.t, x.k, x.lo, x.hi);
    return b;
}

struct Looseness {
    std::vector<double> ratio; // range width / sampled spread, where the spread is well above rounding
    long cases = 0, tops = 0, samples = 0;
    long undecided = 0, undecided_constant = 0; // booleans: undecided, and undecided while every sample agreed
    double worst = 0.0;
    std::string worst_case;
};

void print_report(const char *name, Looseness &L) {
    if (!want_report()) return;
    std::vector<double> &v = L.ratio;
    std::sort(v.begin(), v.end());
    auto q = [&](double f) { return v.empty() ? 0.0 : v[static_cast<size_t>(f * static_cast<double>(v.size() - 1))]; };
    std::printf("%-8s cases %7ld  top %5.1f%%  samples %9ld  width/spread: median %.4g  p90 %.4g  p99 %.4g  max %.4g",
                name, L.cases, 100.0 * static_cast<double>(L.tops) / static_cast<double>(std::max(1L, L.cases)),
                L.samples, q(0.5), q(0.9), q(0.99), v.empty() ? 0.0 : v.back());
    if (L.undecided) std::printf("  undecided %ld (of which every sample agreed: %ld)", L.undecided, L.undecided_constant);
    std::printf("\n");
    if (!L.worst_case.empty()) std::printf("    widest: %s\n", L.worst_case.c_str());
}

// Critical argument values of unary ops, to aim samples at.
void unary_targets(const isf_raa &x, std::vector<double> &out) {
    out.clear();
    double R = rad_of(x);
    double lo = x.c - R, hi = x.c + R;
    out.push_back(0.0);
    out.push_back(DBL_MIN);
    out.push_back(-DBL_MIN);
    out.push_back(x.c);
    if (std::fabs(x.c) < 0x1p52) {
        double f = std::floor(x.c);
        for (double d = -1.0; d <= 2.0; d += 1.0) {
            out.push_back(f + d);
            out.push_back(std::nextafter(f + d, -kInf));
        }
    }
    if (std::fabs(x.c) < 1e12) {
        double j = std::round(x.c / (0.5 * kPi));
        for (double d = -2.0; d <= 2.0; d += 1.0) out.push_back((j + d) * 0.5 * kPi);
    }
    out.erase(std::remove_if(out.begin(), out.end(), [&](double t) { return !(t >= lo && t <= hi); }), out.end());
}

// Hulls of the operands.  Besides the affine range (inflate), an operand may get
//  - a narrower hull: a random sub-interval of its range (samples whose operand value falls outside it
//    are not values of the operand, and are skipped);
//  - no affine part and a half-line hull [L, +inf] or [-inf, H], or a finite hull: its samples are
//    then drawn from the hull itself, +-inf and huge values included (the doubles an overflowed point
//    kernel computes).
// A sample that is NaN requires a top result (a half-line never holds NaN).
enum class HullMode { Affine, Narrow, Up, Down, Finite };
struct OperandHull {
    HullMode mode = HullMode::Affine;
    std::vector<double> draws; // the values of an operand without an affine part
};
bool tri_state_like(const isf_raa &x) { return x.u == 0.0 && x.v == 0.0 && x.t == 0.0 && x.c == 0.5 && x.k == 0.5; }
void hullify(Rng &r, const isf_raa &op, isf_raa &in, OperandHull &h) {
    h = OperandHull{};
    bool exact_op = op.u == 0.0 && op.v == 0.0 && op.t == 0.0 && op.k == 0.0;
    if (exact_op || tri_state_like(op) || isf_raa_is_top(&in)) return;
    double lo, hi;
    isf_raa_range(&in, &lo, &hi);
    if (!(lo > -kInf && hi < kInf)) return;
    double w = r.uni();
    if (w < 0.2) {
        h.mode = HullMode::Narrow;
        double f1 = r.uni(0.0, 0.5), f2 = r.uni(0.5, 1.0);
        in.lo = lo + f1 * (hi - lo);
        in.hi = lo + f2 * (hi - lo);
        if (!(in.lo <= in.hi)) in.lo = lo, in.hi = hi;
        return;
    }
    if (w > 0.3) return;
    double p = r.uni();
    h.mode = p < 0.4 ? HullMode::Up : (p < 0.8 ? HullMode::Down : HullMode::Finite);
    in.c = NAN; // no affine part (the canonical affine top)
    in.u = in.v = in.t = 0.0;
    in.k = kInf;
    double L = op.c - rad_of(op), H = op.c + rad_of(op);
    const double steps[] = {0.0, 1e-300, 1e-9, 1e-3, 0.5, 1.0, 3.0, 40.0, 1e3, 1e20, 1e150, 1e300};
    if (h.mode == HullMode::Up) {
        in.lo = L;
        in.hi = kInf;
        for (double st : steps) h.draws.push_back(L + st);
        h.draws.push_back(DBL_MAX);
        h.draws.push_back(kInf);
        h.draws.push_back(std::nextafter(L, kInf));
    } else if (h.mode == HullMode::Down) {
        in.lo = -kInf;
        in.hi = H;
        for (double st : steps) h.draws.push_back(H - st);
        h.draws.push_back(-DBL_MAX);
        h.draws.push_back(-kInf);
        h.draws.push_back(std::nextafter(H, -kInf));
    } else {
        in.lo = L;
        in.hi = H;
        for (int i = 0; i <= 8; ++i) h.draws.push_back(L + (H - L) * (i / 8.0));
    }
    // (only values inside the hull are values of the operand)
    h.draws.erase(std::remove_if(h.draws.begin(), h.draws.end(), [&](double d) { return !(d >= in.lo && d <= in.hi); }),
                  h.draws.end());
    if (h.draws.empty()) h.draws.push_back(in.lo > -kInf ? in.lo : in.hi);
}

template <class GenF, class RaaF, class PtF>
void check_op(const char *name, uint64_t seed, Kind kind, GenF gen, RaaF raa, PtF point) {
    Rng rng(seed);
    const int ncases = kCases * property_scale();
    long violations = 0, bad_cases = 0;
    int printed = 0;
    Looseness L;
    L.ratio.reserve(static_cast<size_t>(ncases));
    std::vector<double> targets;
    for (int ic = 0; ic < ncases; ++ic) {
        Case cs;
        gen(rng, cs);
        isf_raa in[4];
        OperandHull oh[4];
        for (int i = 0; i < cs.nops; ++i) {
            in[i] = inflate(cs.op[i]);
            hullify(rng, cs.op[i], in[i], oh[i]); // (boolean operands keep theirs)
        }
        isf_raa z;
        raa(cs, in, z);
        double lo, hi;
        bool wellformed = true;
        if (kind == Kind::Value) {
            isf_raa_range(&z, &lo, &hi);
        } else {
            lo = z.c - z.k;
            hi = z.c + z.k;
            wellformed = z.u == 0.0 && z.v == 0.0 && z.t == 0.0 &&
                         ((z.c == 0.0 && z.k == 0.0) || (z.c == 1.0 && z.k == 0.0) || (z.c == 0.5 && z.k == 0.5));
        }
        ++L.cases;
        if (isf_raa_is_top(&z)) ++L.tops;
        double smin = kInf, smax = -kInf;
        bool case_bad = false;
        auto report = [&](const double *e, const double *vals, double v, const char *why) {
            ++violations;
            if (case_bad) return; // the first violation of each case, of at most 6 cases
            case_bad = true;
            ++bad_cases;
            if (printed >= 6) return;
            ++printed;
            std::string msg = std::string(name) + ": " + why + " (case " + std::to_string(ic) + ", seed " +
                              std::to_string(seed) + ")\n";
            if (cs.p != 0.0) msg += "  constant p = " + hexf(cs.p) + "\n";
            msg += "  n = " + std::to_string(cs.n) + ", m = " + std::to_string(cs.m) + "\n";
            for (int i = 0; i < cs.nops; ++i)
                msg += "  operand " + std::to_string(i) + ": " + fmt(cs.op[i]) + "  passed as " + fmt(in[i]) + "\n";
            msg += "  result " + fmt(z) + "  range [" + hexf(lo) + ", " + hexf(hi) + "]\n";
            if (e) {
                msg += "  sample eu=" + hexf(e[0]) + " ev=" + hexf(e[1]) + " et=" + hexf(e[2]);
                for (int i = 0; i < cs.nops; ++i) msg += " ek" + std::to_string(i) + "=" + hexf(e[3 + i]);
                msg += "\n  operand values:";
                for (int i = 0; i < cs.nops; ++i) msg += " " + hexf(vals[i]);
                msg += "\n  point value " + hexf(v) + " (" + std::to_string(v) + ")";
            }
            FAIL_CHECK(msg);
        };
        if (!wellformed) report(nullptr, nullptr, 0.0, "boolean result is not a tri-state {0|1|0.5, k 0|0|0.5}");
        const bool affine = kind == Kind::Value && isf_raa_affine_ok(&z);
        bool need_zero = false;
        auto sample = [&](const double *e) {
            double vals[4], outv[2];
            for (int i = 0; i < cs.nops; ++i) {
                if (!oh[i].draws.empty()) { // an operand without an affine part: a value of its hull
                    size_t n = oh[i].draws.size();
                    size_t j = std::min(n - 1, static_cast<size_t>((e[3 + i] + 1.0) * 0.5 * static_cast<double>(n)));
                    vals[i] = oh[i].draws[j];
                    continue;
                }
                vals[i] = eval(cs.op[i], e[0], e[1], e[2], e[3 + i]);
                if (oh[i].mode == HullMode::Narrow && !(vals[i] >= in[i].lo && vals[i] <= in[i].hi)) return; // not a value
            }
            int nv = point(cs, vals, outv);
            for (int j = 0; j < nv; ++j) {
                double v = outv[j];
                if (std::isnan(v)) {
                    if (kind == Kind::Value && !isf_raa_is_top(&z)) report(e, vals, v, "a NaN sample, but the result is not top");
                    continue;
                }
                ++L.samples;
                if (v < smin) smin = v;
                if (v > smax) smax = v;
                if (!(lo <= v && v <= hi)) {
                    report(e, vals, v, "sample outside the range");
                } else if (affine && std::isfinite(v)) {
                    // Stronger: the result's affine form at the SAME shared symbols eu, ev, et must hold v
                    // for some ek in [-1, 1] (what correlated later ops rely on; a range check cannot see
                    // a wrong sign of u, v or t).  The slack covers only this test's own rounding of w
                    // and of v - w.
                    double w = z.c + z.u * e[0] + z.v * e[1] + z.t * e[2];
                    double M = std::fabs(z.c) + std::fabs(z.u) + std::fabs(z.v) + std::fabs(z.t) + z.k + std::fabs(v);
                    if (!(std::fabs(v - w) <= (z.k + 8.0 * kU * M) * (1.0 + 4.0 * kU) + 1e-300))
                        report(e, vals, v, "sample outside the result's affine form at the same eu, ev, et");
                }
                if (v == 0.0 || (smin < 0.0 && smax > 0.0)) need_zero = true;
            }
        };
        const int D = 3 + cs.nops;
        double e[7];
        for (int bits = 0; bits < (1 << D); ++bits) { // every corner
            for (int d = 0; d < D; ++d) e[d] = (bits >> d) & 1 ? 1.0 : -1.0;
            sample(e);
        }
        for (int s = 0; s < 48; ++s) { // interior points, some on faces and edges
            for (int d = 0; d < D; ++d) {
                double w = rng.uni();
                e[d] = w < 0.15 ? rng.sign() : (w < 0.25 ? 0.0 : rng.sym());
            }
            sample(e);
        }
        if (cs.nops == 1) { // aim at the critical values of unary ops
            const isf_raa &x = cs.op[0];
            unary_targets(x, targets);
            for (double tg : targets) {
                for (int rep = 0; rep < 2; ++rep) {
                    for (int d = 0; d < 4; ++d) e[d] = rep == 0 ? 0.0 : rng.sym();
                    double coef[4] = {x.u, x.v, x.t, x.k};
                    int j = 0;
                    for (int d = 1; d < 4; ++d)
                        if (std::fabs(coef[d]) > std::fabs(coef[j])) j = d;
                    if (coef[j] == 0.0) break;
                    double partial = x.c;
                    for (int d = 0; d < 4; ++d)
                        if (d != j) partial += coef[d] * e[d];
                    e[j] = std::clamp((tg - partial) / coef[j], -1.0, 1.0);
                    sample(e);
                }
            }
        }
        if (kind == Kind::Value && need_zero && !isf_raa_may_contain_zero(&z))
            report(nullptr, nullptr, 0.0, "a sample is 0 (or samples of both signs) but may_contain_zero is 0");
        bool inflation_matters = false; // this test's 1e-300 padding dominates a tiny operand
        for (int i = 0; i < cs.nops; ++i) {
            double R = rad_of(cs.op[i]);
            if (R > 0.0 && R < 1e-297) inflation_matters = true;
        }
        if (kind == Kind::Bool) {
            if (lo < hi) {
                ++L.undecided;
                if (smin == smax) ++L.undecided_constant;
            }
        } else if (!inflation_matters && smax > smin && std::isfinite(lo) && std::isfinite(hi) && std::isfinite(smax - smin) &&
                   smax - smin > 1e-9 * std::max(std::fabs(smin), std::fabs(smax)) && hi - lo > 1e-280) {
            // (tiny ranges are dominated by the absolute DBL_MIN padding and this test's 1e-300: not counted)
            double ratio = (hi - lo) / (smax - smin);
            L.ratio.push_back(ratio);
            if (want_report() && ratio > L.worst) {
                L.worst = ratio;
                L.worst_case = "ratio " + std::to_string(ratio) + " n=" + std::to_string(cs.n) + " p=" + hexf(cs.p);
                for (int i = 0; i < cs.nops; ++i) L.worst_case += " op" + std::to_string(i) + "=" + fmt(cs.op[i]);
                L.worst_case += " -> range [" + hexf(lo) + ", " + hexf(hi) + "], samples [" + hexf(smin) + ", " +
                                hexf(smax) + "]";
            }
        }
    }
    print_report(name, L);
    INFO(name << ": " << violations << " violating samples in " << bad_cases << " of " << ncases << " cases");
    CHECK(violations == 0);
}

// Helpers to write the point lambdas.
#define PT1(expr) [](const Case &cs, const double *x, double *o) { (void)cs; (void)x; o[0] = (expr); return 1; }

// Generators.
auto gen_unary(isf_raa (*f)(Rng &)) {
    return [f](Rng &r, Case &cs) {
        cs.nops = 1;
        cs.op[0] = f(r);
    };
}
auto gen_pair(isf_raa (*f)(Rng &)) {
    return [f](Rng &r, Case &cs) {
        cs.nops = 2;
        cs.op[0] = f(r);
        cs.op[1] = related(r, cs.op[0]);
        if (r.coin()) std::swap(cs.op[0], cs.op[1]);
    };
}

isf_raa gen_general(Rng &r) { return r.coin(0.2) ? around_zero(r) : value(r); }

} // namespace

// ================================================================================================

TEST_CASE("rAA add/sub/neg/scale/divc enclose every sample", "[property][raa][linear]") {
    check_op("add", 101, Kind::Value, gen_pair(gen_general),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_add(&z, &in[0], &in[1]); }, PT1(pt::add(x[0], x[1])));
    check_op("sub", 102, Kind::Value, gen_pair(gen_general),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_sub(&z, &in[0], &in[1]); }, PT1(pt::sub(x[0], x[1])));
    check_op("neg", 103, Kind::Value, gen_unary(gen_general),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_neg(&z, &in[0]); }, PT1(pt::neg(x[0])));
    auto gen_const = [](Rng &r, Case &cs) {
        cs.nops = 1;
        cs.op[0] = gen_general(r);
        switch (r.pick(5)) {
        case 0: cs.p = 0.0; break;
        case 1: cs.p = r.sign() * static_cast<double>(1 + r.pick(10)); break;
        case 2: cs.p = r.sign() * r.logu(-300, -290); break;
        default: cs.p = r.sign() * r.logu(-10, 10);
        }
    };
    check_op("scale", 104, Kind::Value, gen_const,
             [](Case &cs, isf_raa *in, isf_raa &z) { isf_raa_scale(&z, &in[0], cs.p); },
             PT1(pt::scale(x[0], cs.p)));
    check_op("divc", 105, Kind::Value, gen_const,
             [](Case &cs, isf_raa *in, isf_raa &z) { isf_raa_divc(&z, &in[0], cs.p); },
             PT1(pt::divc(x[0], cs.p)));
}

TEST_CASE("rAA mul/square/recip/div enclose every sample", "[property][raa][product]") {
    check_op("mul", 201, Kind::Value, gen_pair(gen_general),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_mul(&z, &in[0], &in[1]); }, PT1(pt::mul(x[0], x[1])));
    check_op("square", 202, Kind::Value, gen_unary(gen_general),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_square(&z, &in[0]); }, PT1(pt::square(x[0])));
    auto gen_den = [](Rng &r) { return r.coin(0.4) ? near_zero(r) : value(r); };
    check_op("recip", 203, Kind::Value, gen_unary(+gen_den),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_recip(&z, &in[0]); }, PT1(pt::recip(x[0])));
    check_op(
        "div", 204, Kind::Value,
        [](Rng &r, Case &cs) {
            cs.nops = 2;
            cs.op[0] = gen_general(r);
            cs.op[1] = r.coin(0.4) ? near_zero(r) : (r.coin(0.3) ? related(r, cs.op[0]) : value(r));
        },
        [](Case &, isf_raa *in, isf_raa &z) { isf_raa_div(&z, &in[0], &in[1]); }, PT1(pt::div(x[0], x[1])));
}

TEST_CASE("rAA powi/pow enclose every sample", "[property][raa][power]") {
    check_op(
        "powi", 301, Kind::Value,
        [](Rng &r, Case &cs) {
            static const int big[] = {8, 10, 15, 16, 31, 32, 33, 100, 1000, -1000, -31, 1 << 20, INT_MAX, INT_MIN,
                                      INT_MIN + 1, 1 << 30};
            cs.nops = 1;
            cs.n = r.coin(0.7) ? r.pick(15) - 7 : big[r.pick(16)];
            int an = cs.n < 0 ? (cs.n == INT_MIN ? INT_MAX : -cs.n) : cs.n;
            if (an > 8 && r.coin(0.8)) {
                // near +-1 so that x^n stays finite and non-zero
                double c = r.sign() * (1.0 + r.sym() * 2.0 / an);
                double rad = r.coin(0.2) ? 0.0 : r.logu(-12, 0) / an;
                cs.op[0] = form(r, c, rad);
            } else {
                switch (r.pick(4)) {
                case 0: cs.op[0] = around_zero(r); break;
                case 1: cs.op[0] = near_zero(r); break;
                default: {
                    double c = r.sign() * r.logu(-3, 2);
                    cs.op[0] = r.coin(0.1) ? exact(c) : form(r, c, radius(r, c) * 1e-3);
                }
                }
            }
        },
        [](Case &cs, isf_raa *in, isf_raa &z) { isf_raa_powi(&z, &in[0], cs.n); }, PT1(pt::powi(x[0], cs.n)));
    check_op(
        "pow", 302, Kind::Value,
        [](Rng &r, Case &cs) {
            static const double ys[] = {0.0, 1.0, 2.0, 0.5, -1.0, -2.5, 3.7, 0.3, 100.0, -0.5, 1e-3, 7.0};
            cs.nops = 2;
            switch (r.pick(6)) {
            case 0: cs.op[0] = near_zero(r); break;
            case 5: cs.op[0] = r.coin() ? exact(-r.logu(-2, 2)) : form(r, -r.logu(-2, 2), r.logu(-9, -1)); break;
            case 1: {
                double c = DBL_MIN * r.uni(0.5, 8.0);
                cs.op[0] = form(r, c, DBL_MIN * r.uni(0.0, 2.0));
                break;
            }
            default: {
                double c = r.logu(-5, 5);
                cs.op[0] = r.coin(0.1) ? exact(c) : form(r, c, c * r.logu(-12, 0) * 0.9);
            }
            }
            if (r.coin(0.5))
                cs.op[1] = exact(r.coin(0.6) ? ys[r.pick(12)] : (r.coin() ? std::round(r.uni(-10, 10)) : r.uni(-10, 10)));
            else {
                double c = r.uni(-6.0, 6.0);
                cs.op[1] = form(r, c, r.logu(-9, 0.5));
            }
        },
        [](Case &, isf_raa *in, isf_raa &z) { isf_raa_pow(&z, &in[0], &in[1]); },
        [](const Case &, const double *x, double *o) {
            o[0] = pt::pow(x[0], x[1]);
            return 1;
        });
}

TEST_CASE("rAA sqrt/exp/log enclose every sample", "[property][raa][elementary]") {
    auto gen_root = [](Rng &r) {
        switch (r.pick(6)) {
        case 0: return around_zero(r);
        case 1: return near_zero(r);
        case 2: return form(r, -r.logu(-3, 3), r.logu(-9, 3)); // negative
        case 3: return form(r, DBL_MIN * r.uni(-2.0, 4.0), DBL_MIN * r.uni(0.0, 3.0));
        default: {
            double c = r.coin(0.2) ? r.logu(-300, 300) : r.logu(-4, 6);
            return r.coin(0.1) ? exact(c) : form(r, c, c * r.logu(-12, 0.2));
        }
        }
    };
    check_op("sqrt", 401, Kind::Value, gen_unary(+gen_root),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_sqrt(&z, &in[0]); }, PT1(pt::sqrt(x[0])));
    check_op("log", 402, Kind::Value, gen_unary(+gen_root),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_log(&z, &in[0]); }, PT1(pt::log(x[0])));
    auto gen_exp = [](Rng &r) {
        switch (r.pick(6)) {
        case 0: return form(r, r.uni(-750.0, 710.0), r.logu(-9, 1.5));
        case 1: return form(r, r.uni(-40.0, 40.0), r.logu(-9, 1));
        case 2: return form(r, r.sign() * r.logu(100, 150), r.logu(-9, 3));
        case 3: return exact(r.uni(-745.0, 709.0));
        case 4: return around_zero(r);
        default: return value(r);
        }
    };
    check_op("exp", 403, Kind::Value, gen_unary(+gen_exp),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_exp(&z, &in[0]); }, PT1(pt::exp(x[0])));
}

TEST_CASE("rAA sqrt holds at the tangent point of its slope", "[property][raa][elementary]") {
    // The slope of sqrt over [a, b] is the secant's, and its bound above is the tangent parallel to it,
    // which touches at m = ((sqrt a + sqrt b) / 2)^2: where the form is tightest.  The rule takes m,
    // sqrt m and sqrt'(m) from sqrt a + sqrt b alone (raa_rules.h, sqrt_pos).  Checked in long double
    // at that point and beside it, through a shared symbol (the form's own value there, not its range).
    std::mt19937_64 g(404);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    // z = sqrt(x), x = c + t et + k ek with every value in [lo, hi]: at the tangent point of [lo, hi] and
    // beside it (steps of `step` of the range's width)
    auto at_tangent = [](const isf_raa &z, double c, double t, double k, double lo, double hi, long double step) {
        long double sl = std::sqrt(static_cast<long double>(lo)), sh = std::sqrt(static_cast<long double>(hi));
        long double m = (sl + sh) * (sl + sh) / 4;
        for (int q = -3; q <= 3; q++) {
            long double xv = m + q * (static_cast<long double>(hi) - lo) * step;
            long double et = (xv - c) / t;
            if (!(std::fabs(et) <= 1)) continue;
            for (long double ek : {-1.0L, 0.0L, 1.0L}) {
                long double f = std::sqrt(c + t * et + k * ek), fz = z.c + z.t * et;
                INFO("c " << c << " t " << t << " k " << k << " lo " << lo << " hi " << hi << " et " << static_cast<double>(et));
                if (isf_raa_affine_ok(&z)) REQUIRE(std::fabs(f - fz) <= static_cast<long double>(z.k));
                REQUIRE(f >= z.lo);
                REQUIRE(f <= z.hi);
            }
        }
    };
    long cases = 0;
    for (int i = 0; i < 20000 * property_scale(); i++) {
        double c = std::ldexp(0.5 + uni(g), static_cast<int>(uni(g) * 120) - 60);
        double t = c * std::ldexp(uni(g), -static_cast<int>(uni(g) * 52)) * (uni(g) < 0.5 ? -1 : 1);
        double k = uni(g) < 0.5 ? 0.0 : std::fabs(t) * uni(g) * 0.25;
        isf_raa x, z;
        isf_raa_make(&x, c, 0.0, 0.0, t, k);
        double lo, hi;
        isf_raa_range(&x, &lo, &hi);
        if (!(lo > 0.0) || t == 0.0) continue;
        isf_raa_sqrt(&z, &x);
        cases++;
        REQUIRE(isf_raa_affine_ok(&z));
        at_tangent(z, c, t, k, lo, hi, 1e-3L);
    }
    CHECK(cases > 10000 * property_scale());
    // Ranges whose tangent point is subnormal (a hull of a few subnormal ulps, as the square of a tiny
    // value has): (s / 2)^2 would round there far above U relative, so the rule takes the tangent
    // from its own root (raa_rules.h, sqrt_pos).
    long tiny = 0;
    for (int i = 0; i < 20000 * property_scale(); i++) {
        int64_t n1 = 1 + static_cast<int64_t>(uni(g) * std::ldexp(1.0, static_cast<int>(uni(g) * 40)));
        int64_t n2 = n1 + 2 * (1 + static_cast<int64_t>(uni(g) * static_cast<double>(n1) * (uni(g) < 0.5 ? 0.01 : 2.0)));
        double L = std::ldexp(static_cast<double>(n1), -1074), H = std::ldexp(static_cast<double>(n2), -1074);
        double c = std::ldexp(static_cast<double>((n1 + n2) / 2), -1074), t = std::ldexp(static_cast<double>((n2 - n1) / 2), -1074);
        if (!(H < 0x1p-1000)) continue;
        isf_raa x, z;
        isf_raa_make(&x, c, 0.0, 0.0, t, 0.0);
        x.lo = L, x.hi = H; // (every value c + t et lies there)
        isf_raa_sqrt(&z, &x);
        tiny++;
        at_tangent(z, c, t, 0.0, L, H, 1e-2L);
    }
    CHECK(tiny > 1000 * property_scale());
}

TEST_CASE("rAA sin/cos enclose every sample", "[property][raa][trig]") {
    auto gen_trig = [](Rng &r) {
        double c;
        switch (r.pick(5)) {
        case 0: c = r.sign() * r.logu(-3, 7); break;
        case 1: c = std::floor(r.uni(-1.0, 1.0) * r.logu(0, 6.5)) * 0.5 * kPi + r.sym() * 1e-3; break;
        case 2: c = 0.0; break;
        case 3: c = r.uni(-10.0, 10.0); break;
        default: c = r.sign() * r.uni(1e6, 1e7);
        }
        double rad;
        switch (r.pick(5)) {
        case 0: rad = r.uni(0.0, 8.0); break;
        case 1: rad = r.uni(2.9, 3.3); break; // widths around 2 pi
        case 2: rad = r.logu(-12, -3) * std::max(1.0, std::fabs(c)); break;
        default: rad = r.logu(-9, 1);
        }
        if (r.coin(0.1)) rad = 0.0;
        return form(r, c, rad);
    };
    check_op("sin", 501, Kind::Value, gen_unary(+gen_trig),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_sin(&z, &in[0]); }, PT1(pt::sin(x[0])));
    check_op("cos", 502, Kind::Value, gen_unary(+gen_trig),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_cos(&z, &in[0]); }, PT1(pt::cos(x[0])));
}

TEST_CASE("rAA abs/min/max/floor/fract enclose every sample", "[property][raa][piecewise]") {
    check_op("abs", 601, Kind::Value, gen_unary(gen_general),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_abs(&z, &in[0]); }, PT1(pt::abs(x[0])));
    check_op("min", 602, Kind::Value, gen_pair(gen_general),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_min(&z, &in[0], &in[1]); }, PT1(pt::min(x[0], x[1])));
    check_op("max", 603, Kind::Value, gen_pair(gen_general),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_max(&z, &in[0], &in[1]); }, PT1(pt::max(x[0], x[1])));
    auto gen_fl = [](Rng &r) { return r.coin(0.7) ? near_integer(r) : value(r); };
    check_op("floor", 604, Kind::Value, gen_unary(+gen_fl),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_floor(&z, &in[0]); }, PT1(pt::floor(x[0])));
    check_op("fract", 605, Kind::Value, gen_unary(+gen_fl),
             [](Case &, isf_raa *in, isf_raa &z) { isf_raa_fract(&z, &in[0]); }, PT1(pt::fract(x[0])));
}

TEST_CASE("rAA comparisons enclose every sample", "[property][raa][compare]") {
    for (int w = 0; w < 6; ++w) {
        check_op(
            kCmpName[w], 700 + static_cast<uint64_t>(w), Kind::Bool,
            [w](Rng &r, Case &cs) {
                cs.n = w;
                cs.nops = 2;
                cs.op[0] = gen_general(r);
                cs.op[1] = related(r, cs.op[0]);
                if (r.coin()) std::swap(cs.op[0], cs.op[1]);
            },
            [](Case &cs, isf_raa *in, isf_raa &z) { kCmp[cs.n](&z, &in[0], &in[1]); },
            PT1(pt::cmp(cs.n, x[0], x[1])));
    }
}

namespace {
// Two values whose comparison is true, false or undecided over the cell, at random.
void gen_cmp_pair(Rng &r, Case &cs, int at) {
    cs.op[at] = r.coin(0.2) ? exact(static_cast<double>(r.pick(3))) : gen_general(r);
    cs.op[at + 1] = r.coin(0.2) ? exact(static_cast<double>(r.pick(3))) : related(r, cs.op[at]);
}
} // namespace

TEST_CASE("rAA and/or/not enclose every sample", "[property][raa][logic]") {
    auto gen2 = [](Rng &r, Case &cs) {
        cs.nops = 4;
        cs.n = r.pick(6);
        cs.m = r.pick(6);
        gen_cmp_pair(r, cs, 0);
        gen_cmp_pair(r, cs, 2);
    };
    check_op(
        "and", 801, Kind::Bool, gen2,
        [](Case &cs, isf_raa *in, isf_raa &z) {
            isf_raa b1, b2;
            kCmp[cs.n](&b1, &in[0], &in[1]);
            kCmp[cs.m](&b2, &in[2], &in[3]);
            isf_raa_and(&z, &b1, &b2);
        },
        PT1(pt::land(pt::cmp(cs.n, x[0], x[1]), pt::cmp(cs.m, x[2], x[3]))));
    check_op(
        "or", 802, Kind::Bool, gen2,
        [](Case &cs, isf_raa *in, isf_raa &z) {
            isf_raa b1, b2;
            kCmp[cs.n](&b1, &in[0], &in[1]);
            kCmp[cs.m](&b2, &in[2], &in[3]);
            isf_raa_or(&z, &b1, &b2);
        },
        PT1(pt::lor(pt::cmp(cs.n, x[0], x[1]), pt::cmp(cs.m, x[2], x[3]))));
    check_op(
        "not", 803, Kind::Bool,
        [](Rng &r, Case &cs) {
            cs.nops = 2;
            cs.n = r.pick(6);
            gen_cmp_pair(r, cs, 0);
        },
        [](Case &cs, isf_raa *in, isf_raa &z) {
            isf_raa b;
            kCmp[cs.n](&b, &in[0], &in[1]);
            isf_raa_not(&z, &b);
        },
        PT1(pt::lnot(pt::cmp(cs.n, x[0], x[1]))));
}

TEST_CASE("rAA select/join enclose every sample", "[property][raa][select]") {
    check_op(
        "select", 901, Kind::Value,
        [](Rng &r, Case &cs) {
            cs.nops = 4;
            cs.n = r.pick(6);
            gen_cmp_pair(r, cs, 0);
            cs.op[2] = gen_general(r);
            cs.op[3] = r.coin(0.5) ? related(r, cs.op[2]) : gen_general(r);
        },
        [](Case &cs, isf_raa *in, isf_raa &z) {
            isf_raa c;
            kCmp[cs.n](&c, &in[0], &in[1]);
            isf_raa_select(&z, &c, &in[2], &in[3]);
        },
        PT1(pt::select(pt::cmp(cs.n, x[0], x[1]), x[2], x[3])));
    // three operands, the condition correlated with a branch: select(x cmp y, x, b) or select(x cmp y, b, y)
    check_op(
        "select3", 903, Kind::Value,
        [](Rng &r, Case &cs) {
            cs.nops = 3;
            cs.n = r.pick(6);
            cs.m = r.pick(2);
            gen_cmp_pair(r, cs, 0);
            cs.op[2] = r.coin(0.5) ? related(r, cs.op[cs.m]) : gen_general(r);
        },
        [](Case &cs, isf_raa *in, isf_raa &z) {
            isf_raa c;
            kCmp[cs.n](&c, &in[0], &in[1]);
            if (cs.m == 0)
                isf_raa_select(&z, &c, &in[0], &in[2]);
            else
                isf_raa_select(&z, &c, &in[2], &in[1]);
        },
        PT1(cs.m == 0 ? pt::select(pt::cmp(cs.n, x[0], x[1]), x[0], x[2])
                      : pt::select(pt::cmp(cs.n, x[0], x[1]), x[2], x[1])));
    // join: encloses every sample of a and every sample of b
    check_op(
        "join", 902, Kind::Value, gen_pair(gen_general),
        [](Case &, isf_raa *in, isf_raa &z) { isf_raa_join(&z, &in[0], &in[1]); },
        [](const Case &, const double *x, double *o) {
            o[0] = x[0];
            o[1] = x[1];
            return 2;
        });
}

// ================================================================================================
// Top, NaN and inf.

namespace {
std::vector<isf_raa> top_variants() {
    isf_raa canon;
    isf_raa_top(&canon);
    const double N = NAN;
    return {canon,
            {kInf, 0, 0, 0, 0, -kInf, kInf},
            {-kInf, 0, 0, 0, 0, -kInf, kInf},
            {N, 0, 0, 0, 0, -kInf, kInf},
            {1.0, kInf, 0, 0, 0, -kInf, kInf},
            {1.0, 0, -kInf, 0, 0, -kInf, kInf},
            {1.0, 0, 0, N, 0, -kInf, kInf},
            {1.0, N, 0, 0, 0, -kInf, kInf},
            {-2.0, 0, 0, 0, kInf, -kInf, kInf},
            {0.0, 0, 0, 0, N, -kInf, kInf},
            {1e308, 1e308, 0, 0, 0, -kInf, kInf},
            {0.0, 1e308, -1e308, 0, 0, -kInf, kInf},
            {1.5, 0.25, 0.25, kInf, 1.0, -kInf, kInf},
            {N, N, N, N, N, -kInf, kInf}};
}

bool canonical_top(const isf_raa &z) {
    return std::isnan(z.c) && z.u == 0.0 && z.v == 0.0 && z.t == 0.0 && z.k == kInf;
}
bool undecided_or_top(const isf_raa &z) {
    return isf_raa_is_top(&z) || (z.c - z.k <= 0.0 && z.c + z.k >= 1.0);
}
bool contains01(const isf_raa &z, double v) { return isf_raa_is_top(&z) || (z.c - z.k <= v && v <= z.c + z.k); }
isf_raa tri(int s) { return s == 0 ? exact(0.0) : (s == 1 ? exact(1.0) : isf_raa{0.5, 0, 0, 0, 0.5, 0.0, 1.0}); }
} // namespace

TEST_CASE("rAA ops map top (inf or NaN coefficients) to top", "[property][raa][special]") {
    Rng rng(1001);
    const auto tops = top_variants();
    struct Un {
        const char *name;
        RaaUn f;
    };
    struct Bin {
        const char *name;
        RaaBin f;
    };
    const Un un[] = {{"neg", isf_raa_neg},     {"recip", isf_raa_recip}, {"square", isf_raa_square},
                     {"sqrt", isf_raa_sqrt},   {"exp", isf_raa_exp},     {"log", isf_raa_log},
                     {"sin", isf_raa_sin},     {"cos", isf_raa_cos},     {"abs", isf_raa_abs},
                     {"floor", isf_raa_floor}, {"fract", isf_raa_fract}};
    const Bin bin[] = {{"add", isf_raa_add}, {"sub", isf_raa_sub}, {"mul", isf_raa_mul}, {"div", isf_raa_div},
                       {"pow", isf_raa_pow}, {"min", isf_raa_min}, {"max", isf_raa_max}, {"join", isf_raa_join}};
    const int reps = 50 * property_scale();
    for (const isf_raa &T : tops) {
        CAPTURE(fmt(T));
        CHECK(isf_raa_is_top(&T));
        double lo, hi;
        isf_raa_range(&T, &lo, &hi);
        CHECK((lo == -kInf && hi == kInf));
        CHECK(isf_raa_may_contain_zero(&T));
        CHECK(isf_raa_radius(&T) == kInf);
        for (const Un &op : un) {
            isf_raa z;
            op.f(&z, &T);
            INFO(op.name << "(top) = " << fmt(z));
            CHECK(canonical_top(z));
        }
        // two tops, also two whose huge coefficients cancel
        const isf_raa M = {-T.c, -T.u, -T.v, -T.t, T.k, -T.hi, -T.lo};
        for (const Bin &op : bin) {
            isf_raa z1, z2;
            op.f(&z1, &T, &T);
            op.f(&z2, &T, &M);
            INFO(op.name << "(top, top) = " << fmt(z1) << "; " << op.name << "(top, " << fmt(M) << ") = " << fmt(z2));
            CHECK(canonical_top(z1));
            CHECK(canonical_top(z2));
        }
        for (int w = 0; w < 6; ++w) {
            isf_raa z1, z2;
            kCmp[w](&z1, &T, &T);
            kCmp[w](&z2, &T, &M);
            INFO(kCmpName[w] << "(top, top) = " << fmt(z1) << "; (top, mirrored top) = " << fmt(z2));
            CHECK(undecided_or_top(z1));
            CHECK(undecided_or_top(z2));
        }
        for (int rep = 0; rep < reps; ++rep) {
            isf_raa y = inflate(value(rng));
            for (const Bin &op : bin) {
                isf_raa z1, z2;
                op.f(&z1, &T, &y);
                op.f(&z2, &y, &T);
                INFO(op.name << " with top and " << fmt(y) << ": " << fmt(z1) << ", " << fmt(z2));
                CHECK(canonical_top(z1));
                CHECK(canonical_top(z2));
            }
            double c = rng.coin(0.2) ? 0.0 : rng.sign() * rng.logu(-5, 5);
            int n = rng.pick(21) - 10;
            if (n == 0) n = 3; // powi(x, 0) is exactly 1 in the point kernel, even for NaN x
            isf_raa zs, zd, zp;
            isf_raa_scale(&zs, &T, c);
            isf_raa_divc(&zd, &T, c);
            isf_raa_powi(&zp, &T, n);
            INFO("scale/divc by " << hexf(c) << ", powi " << n << ": " << fmt(zs) << " " << fmt(zd) << " "
                                  << fmt(zp));
            CHECK(canonical_top(zs));
            CHECK(canonical_top(zd));
            CHECK(canonical_top(zp));
            // comparisons with a top operand are undecided
            for (int w = 0; w < 6; ++w) {
                isf_raa z1, z2;
                kCmp[w](&z1, &T, &y);
                kCmp[w](&z2, &y, &T);
                INFO(kCmpName[w] << " with top: " << fmt(z1) << ", " << fmt(z2));
                CHECK(undecided_or_top(z1));
                CHECK(undecided_or_top(z2));
            }
            // select: a top condition joins both branches; a top branch makes the result top unless
            // the condition is decided for the other branch
            isf_raa zc;
            isf_raa_select(&zc, &T, &y, &y);
            {
                double l, h, yl, yh;
                isf_raa_range(&zc, &l, &h);
                isf_raa_range(&y, &yl, &yh);
                INFO("select(top, y, y) = " << fmt(zc));
                CHECK((l <= yl && yh <= h));
            }
            for (int s = 0; s < 3; ++s) {
                isf_raa cond = tri(s), z1, z2;
                isf_raa_select(&z1, &cond, &T, &y);
                isf_raa_select(&z2, &cond, &y, &T);
                INFO("select(" << fmt(cond) << ", top, y) = " << fmt(z1) << "; select(cond, y, top) = " << fmt(z2));
                if (s == 0) {
                    CHECK(std::memcmp(&z1, &y, sizeof y) == 0);
                    CHECK(isf_raa_is_top(&z2));
                } else if (s == 1) {
                    CHECK(isf_raa_is_top(&z1));
                    CHECK(std::memcmp(&z2, &y, sizeof y) == 0);
                } else {
                    CHECK(isf_raa_is_top(&z1));
                    CHECK(isf_raa_is_top(&z2));
                }
            }
        }
        // and / or / not with a top operand: the top boolean may be 0 or 1
        for (int s = 0; s < 3; ++s) {
            isf_raa b = tri(s), z1, z2, z3, z4;
            isf_raa_and(&z1, &T, &b);
            isf_raa_and(&z2, &b, &T);
            isf_raa_or(&z3, &T, &b);
            isf_raa_or(&z4, &b, &T);
            INFO("and/or(top, " << fmt(b) << "): " << fmt(z1) << " " << fmt(z2) << " " << fmt(z3) << " "
                                << fmt(z4));
            for (double tv : {0.0, 1.0}) {
                for (double bv : {0.0, 1.0}) {
                    if (!(b.c - b.k <= bv && bv <= b.c + b.k)) continue;
                    CHECK(contains01(z1, pt::land(tv, bv)));
                    CHECK(contains01(z2, pt::land(bv, tv)));
                    CHECK(contains01(z3, pt::lor(tv, bv)));
                    CHECK(contains01(z4, pt::lor(bv, tv)));
                }
            }
        }
        isf_raa zn;
        isf_raa_not(&zn, &T);
        INFO("not(top) = " << fmt(zn));
        CHECK(undecided_or_top(zn));
        // and of not(top) with true must still be undecided
        isf_raa yes = tri(1), za;
        isf_raa_and(&za, &zn, &yes);
        INFO("and(not(top), true) = " << fmt(za));
        CHECK(undecided_or_top(za));
    }
    // a non-finite constant in scale / divc
    for (int rep = 0; rep < reps; ++rep) {
        isf_raa y = inflate(value(rng)), z;
        for (double c : {kInf, -kInf, static_cast<double>(NAN)}) {
            isf_raa_scale(&z, &y, c);
            INFO("scale(" << fmt(y) << ", " << c << ") = " << fmt(z));
            CHECK(isf_raa_is_top(&z));
        }
        isf_raa_divc(&z, &y, static_cast<double>(NAN));
        INFO("divc(y, NaN) = " << fmt(z));
        CHECK(isf_raa_is_top(&z));
        isf_raa_divc(&z, &y, 0.0);
        INFO("divc(y, 0) = " << fmt(z));
        CHECK(isf_raa_is_top(&z));
    }
    // a non-finite constant gives top
    isf_raa z;
    for (double c : {kInf, -kInf, static_cast<double>(NAN)}) {
        isf_raa_const(&z, c);
        CHECK(isf_raa_is_top(&z));
    }
}

// ================================================================================================
// Tightness sanity.

namespace {
int tight_reps() { return 2000 * property_scale(); }
} // namespace

// An exact operand of a smooth op: the result's radius is a few ulps, <= 1e-12 * (1 + |value|).
TEST_CASE("rAA smooth unary ops of an exact operand are nearly exact", "[property][raa][tightness]") {
    Rng rng(2001);
    const int reps = tight_reps();
    struct Smooth {
        const char *name;
        RaaUn f;
        double (*p)(double);
        double lo_e10, hi_e10; // |operand| range (log10)
        bool neg_ok;
    };
    const Smooth smooth[] = {
        {"neg", isf_raa_neg, pt::neg, -300, 300, true},
        {"square", isf_raa_square, pt::square, -150, 150, true},
        {"recip", isf_raa_recip, pt::recip, -300, 300, true},
        {"sqrt", isf_raa_sqrt, pt::sqrt, -300, 300, false},
        {"exp", isf_raa_exp, pt::exp, -3, 2.85, true},
        {"log", isf_raa_log, pt::log, -300, 300, false},
        {"sin", isf_raa_sin, pt::sin, -3, 7, true},
        {"cos", isf_raa_cos, pt::cos, -3, 7, true},
    };
    for (const Smooth &s : smooth) {
        double worst = 0.0, worst_c = 0.0;
        for (int rep = 0; rep < reps; ++rep) {
            double c = rng.logu(s.lo_e10, s.hi_e10);
            if (s.neg_ok && rng.coin()) c = -c;
            isf_raa x = exact(c), z;
            s.f(&z, &x);
            double v = s.p(c);
            double R = isf_raa_radius(&z);
            double lo, hi;
            isf_raa_range(&z, &lo, &hi);
            INFO(s.name << "(" << hexf(c) << ") = " << fmt(z) << ", point value " << hexf(v));
            REQUIRE((lo <= v && v <= hi));
            double rel = R / (1.0 + std::fabs(v));
            if (rel > worst) {
                worst = rel;
                worst_c = c;
            }
        }
        INFO(s.name << " on exact operands: worst radius / (1 + |value|) = " << worst << " at c = " << hexf(worst_c));
        CHECK(worst <= 1e-12);
        if (want_report())
            std::printf("exact %-7s worst radius/(1+|value|) %.3g at c=%a\n", s.name, worst, worst_c);
    }
}

TEST_CASE("rAA binary ops, powi and pow of exact operands are nearly exact", "[property][raa][tightness]") {
    Rng rng(2002);
    const int reps = tight_reps();
    {
        double worst = 0.0;
        std::string where;
        for (int rep = 0; rep < reps; ++rep) {
            double a = rng.sign() * rng.logu(-100, 100), b = rng.sign() * rng.logu(-100, 100);
            int n = rng.pick(11) - 5;
            double ca = rng.uni(0.5, 2.0) * (rng.coin() ? 1.0 : -1.0);
            double pa = std::fabs(a), py = rng.uni(-3.0, 3.0);
            isf_raa xa = exact(a), xb = exact(b), xc = exact(ca), xp = exact(pa), xy = exact(py), z;
            auto one = [&](const char *name, double v) {
                double lo, hi;
                isf_raa_range(&z, &lo, &hi);
                INFO(name << " on exact operands a=" << hexf(a) << " b=" << hexf(b) << " n=" << n << " y=" << hexf(py)
                          << ": " << fmt(z) << ", point value " << hexf(v));
                REQUIRE((lo <= v && v <= hi));
                double rel = isf_raa_radius(&z) / (1.0 + std::fabs(v));
                if (rel > worst) {
                    worst = rel;
                    where = std::string(name) + " a=" + hexf(a) + " b=" + hexf(b) + " n=" + std::to_string(n);
                }
            };
            isf_raa_add(&z, &xa, &xb);
            one("add", pt::add(a, b));
            isf_raa_sub(&z, &xa, &xb);
            one("sub", pt::sub(a, b));
            isf_raa_div(&z, &xa, &xb);
            one("div", pt::div(a, b));
            isf_raa_scale(&z, &xa, b);
            one("scale", pt::scale(a, b));
            isf_raa_divc(&z, &xa, b);
            one("divc", pt::divc(a, b));
            isf_raa_powi(&z, &xc, n);
            one("powi", pt::powi(ca, n));
            isf_raa_pow(&z, &xp, &xy);
            if (!isf_raa_is_top(&z)) one("pow", pt::pow(pa, py));
        }
        INFO("binary ops on exact operands: worst radius / (1 + |value|) = " << worst << " (" << where << ")");
        CHECK(worst <= 1e-12);
    }
}

TEST_CASE("rAA mul of two exact constants is nearly exact", "[property][raa][tightness]") {
    Rng rng(2003);
    const int reps = tight_reps();
    // a few ulps of the product
    for (int rep = 0; rep < reps; ++rep) {
        double a = rng.sign() * rng.logu(-150, 150), b = rng.sign() * rng.logu(-150, 150);
        isf_raa xa = exact(a), xb = exact(b), z;
        isf_raa_mul(&z, &xa, &xb);
        double p = a * b;
        INFO("mul(" << hexf(a) << ", " << hexf(b) << ") = " << fmt(z));
        CHECK(z.c == p);
        CHECK((z.u == 0.0 && z.v == 0.0 && z.t == 0.0));
        CHECK(isf_raa_radius(&z) <= 8.0 * kU * std::fabs(p) + 4.0 * DBL_MIN);
    }
}

TEST_CASE("rAA sqrt near 2 is near-linear on small cells", "[property][raa][tightness]") {
    Rng rng(2004);
    const int reps = tight_reps();
    // radius <= 1.01 * r / (2 sqrt 2) + 1e-15 for a small radius r around c = 2
    for (int rep = 0; rep < reps; ++rep) {
        double r = rng.logu(-9, -3);
        isf_raa x = form(rng, 2.0, r), z;
        double R = rad_of(x);
        isf_raa_sqrt(&z, &x);
        double bound = 1.01 * R / (2.0 * std::sqrt(2.0)) + 1e-15;
        INFO("sqrt(" << fmt(x) << ") = " << fmt(z) << ", radius " << isf_raa_radius(&z) << " > bound " << bound);
        CHECK(isf_raa_radius(&z) <= bound);
    }
}

TEST_CASE("rAA abs of a value with lo >= 0 is that value", "[property][raa][tightness]") {
    Rng rng(2005);
    const int reps = tight_reps();
    for (int rep = 0; rep < reps; ++rep) {
        isf_raa x = value(rng), z;
        double lo, hi;
        isf_raa_range(&x, &lo, &hi);
        if (!(lo >= 0.0)) {
            x.c = std::fabs(x.c) + 2.0 * rad_of(x);
            isf_raa_range(&x, &lo, &hi);
            if (!(lo >= 0.0)) continue;
        }
        isf_raa_abs(&z, &x);
        INFO("abs(" << fmt(x) << ") = " << fmt(z));
        CHECK(std::memcmp(&z, &x, sizeof x) == 0);
    }
}
