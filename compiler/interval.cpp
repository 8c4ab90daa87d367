#include "interval.hpp"

#include "point_ops.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <vector>

namespace isf {

namespace {

const double kInf = INFINITY;
const Interval kWhole{-kInf, kInf};

// Outward by a few ulps: covers a correctly rounded op (1 ulp would do) and libm (within 2 ulps).
double down(double x, int ulps = 1) {
    for (int i = 0; i < ulps; i++) x = std::nextafter(x, -kInf);
    return x;
}
double up(double x, int ulps = 1) {
    for (int i = 0; i < ulps; i++) x = std::nextafter(x, kInf);
    return x;
}
Interval make(double lo, double hi, int ulps = 1) {
    if (std::isnan(lo) || std::isnan(hi)) return kWhole;
    return {down(lo, ulps), up(hi, ulps)};
}
bool exact(const Interval& a) { return a.lo == a.hi; }

Interval mul(Interval a, Interval b) {
    double p[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
    for (double v : p)
        if (std::isnan(v)) return kWhole; // 0 * inf
    return make(*std::min_element(p, p + 4), *std::max_element(p, p + 4));
}
Interval recip(Interval b) {
    if (b.lo <= 0 && b.hi >= 0) return kWhole;
    return make(1.0 / b.hi, 1.0 / b.lo);
}
Interval monotone(double (*f)(double), Interval a, int ulps) { return make(f(a.lo), f(a.hi), ulps); }

// sin or cos over [lo, hi]: the endpoint values, widened to +-1 where an extremum lies inside.
Interval sinusoid(Interval a, bool is_cos) {
    if (!(a.hi - a.lo < 2 * M_PI) || std::fabs(a.lo) > 1e15 || std::fabs(a.hi) > 1e15) return {-1, 1};
    double fa = is_cos ? std::cos(a.lo) : std::sin(a.lo), fb = is_cos ? std::cos(a.hi) : std::sin(a.hi);
    Interval r = make(std::min(fa, fb), std::max(fa, fb), 2);
    double phase = is_cos ? 0.0 : M_PI / 2; // maxima at phase + 2k pi, minima at phase + pi + 2k pi
    // extrema at phase + k*pi; widen a little for the rounding of k*pi
    double k0 = std::ceil((a.lo - phase) / M_PI - 1e-9), k1 = std::floor((a.hi - phase) / M_PI + 1e-9);
    for (double k = k0; k <= k1; k += 1) {
        if (std::fmod(std::fabs(k), 2.0) == 0) r.hi = 1;
        else r.lo = -1;
    }
    r.lo = std::max(r.lo, -1.0);
    r.hi = std::min(r.hi, 1.0);
    return r;
}

Interval powi_iv(Interval a, int n) {
    if (n == 0) return {1, 1};
    if (n < 0) return recip(powi_iv(a, -n));
    int ulps = 2 * 32 + 2;
    double pa = powi(a.lo, n), pb = powi(a.hi, n);
    if (n % 2 == 1) return make(pa, pb, ulps);
    if (a.lo >= 0) return make(pa, pb, ulps);
    if (a.hi <= 0) return make(pb, pa, ulps);
    return {0, up(std::max(pa, pb), ulps)};
}

Interval boolean(bool lo, bool hi) { return {double(lo), double(hi)}; }

} // namespace

Interval eval_interval(const Graph& g, const Interval xyz[3], const double* params, size_t output) {
    std::vector<Interval> v(g.size());
    for (uint32_t i = 0; i < g.size(); i++) {
        const Node& n = g.nodes[i];
        int ar = op_arity(n.op);
        Interval a = ar > 0 ? v[n.a] : Interval{0, 0}, b = ar > 1 ? v[n.b] : Interval{0, 0}, c = ar > 2 ? v[n.c] : Interval{0, 0};
        Interval r = kWhole;
        bool whole_in = (ar > 0 && !(std::isfinite(a.lo) && std::isfinite(a.hi))) ||
                        (ar > 1 && !op_is_bool(n.op) && !(std::isfinite(b.lo) && std::isfinite(b.hi)));
        switch (n.op) {
        case Op::Const:
        case Op::BConst: r = {n.value, n.value}; break;
        case Op::Param: r = {params[n.iarg], params[n.iarg]}; break;
        case Op::VarX: r = xyz[0]; break;
        case Op::VarY: r = xyz[1]; break;
        case Op::VarZ: r = xyz[2]; break;
        case Op::Neg: r = {-a.hi, -a.lo}; break;
        case Op::Add: r = exact(a) && exact(b) ? Interval{a.lo + b.lo, a.lo + b.lo} : make(a.lo + b.lo, a.hi + b.hi); break;
        case Op::Sub: r = exact(a) && exact(b) ? Interval{a.lo - b.lo, a.lo - b.lo} : make(a.lo - b.hi, a.hi - b.lo); break;
        case Op::Mul: r = exact(a) && exact(b) ? Interval{a.lo * b.lo, a.lo * b.lo} : mul(a, b); break;
        case Op::Div: r = exact(a) && exact(b) ? Interval{a.lo / b.lo, a.lo / b.lo} : mul(a, recip(b)); break;
        case Op::Square: r = powi_iv(a, 2); break;
        case Op::PowI: r = powi_iv(a, n.iarg); break;
        case Op::Pow:
            if (a.lo > 0) {
                Interval l = monotone([](double x) { return std::log(x); }, a, 2);
                Interval m = mul(b, l);
                r = monotone([](double x) { return std::exp(x); }, m, 4);
            }
            break;
        case Op::Sqrt: r = make(a.lo < 0 ? 0 : std::sqrt(a.lo), a.hi < 0 ? 0 : std::sqrt(a.hi)); break;
        case Op::Exp: r = monotone([](double x) { return std::exp(x); }, a, 2); break;
        case Op::Log: r = monotone(log_clamped, a, 2); break;
        case Op::Sin: r = sinusoid(a, false); break;
        case Op::Cos: r = sinusoid(a, true); break;
        case Op::Abs:
            r = a.lo >= 0 ? a : a.hi <= 0 ? Interval{-a.hi, -a.lo} : Interval{0, std::max(-a.lo, a.hi)};
            break;
        case Op::Min: r = {std::min(a.lo, b.lo), std::min(a.hi, b.hi)}; break;
        case Op::Max: r = {std::max(a.lo, b.lo), std::max(a.hi, b.hi)}; break;
        case Op::Floor: r = {std::floor(a.lo), std::floor(a.hi)}; break;
        case Op::Fract: r = std::floor(a.lo) == std::floor(a.hi) ? make(a.lo - std::floor(a.lo), a.hi - std::floor(a.lo)) : Interval{0, 1}; break;
        case Op::Lt: r = boolean(a.hi < b.lo, a.lo < b.hi); break;
        case Op::Le: r = boolean(a.hi <= b.lo, a.lo <= b.hi); break;
        case Op::Gt: r = boolean(a.lo > b.hi, a.hi > b.lo); break;
        case Op::Ge: r = boolean(a.lo >= b.hi, a.hi >= b.lo); break;
        case Op::Eq: r = boolean(exact(a) && exact(b) && a.lo == b.lo, a.lo <= b.hi && b.lo <= a.hi); break;
        case Op::Ne: r = boolean(a.hi < b.lo || b.hi < a.lo, !(exact(a) && exact(b) && a.lo == b.lo)); break;
        case Op::And: r = {std::min(a.lo, b.lo), std::min(a.hi, b.hi)}; break;
        case Op::Or: r = {std::max(a.lo, b.lo), std::max(a.hi, b.hi)}; break;
        case Op::Not: r = {1 - a.hi, 1 - a.lo}; break;
        case Op::Select:
            if (a.lo == 1) r = b;
            else if (a.hi == 0) r = c;
            else r = {std::min(b.lo, c.lo), std::max(b.hi, c.hi)};
            whole_in = !(std::isfinite(b.lo) && std::isfinite(b.hi) && std::isfinite(c.lo) && std::isfinite(c.hi)) &&
                       !(a.lo == 1 || a.hi == 0);
            break;
        }
        if (op_is_bool(n.op)) {
            if (whole_in) r = {0, 1};
        } else if (whole_in || std::isnan(r.lo) || std::isnan(r.hi)) {
            r = kWhole;
        }
        v[i] = r;
    }
    return v[g.outputs[output]];
}

} // namespace isf
