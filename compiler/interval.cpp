#include "interval.hpp"

#include "point_ops.hpp"

#include "isf/noise.h"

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

// ---- noise, by the natural interval extension of each noise's formula (the baseline for
// bench/tightness; the rAA rules are in runtime/noise.c) ----

const double kNoiseErr = 1e-13; // the point functions' rounding (runtime/noise.c)

Interval hull(Interval a, Interval b) { return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)}; }
Interval add(Interval a, Interval b) { return make(a.lo + b.lo, a.hi + b.hi); }
Interval sub(Interval a, Interval b) { return make(a.lo - b.hi, a.hi - b.lo); }
Interval cst(double c) { return {c, c}; }
Interval square(Interval a) { return powi_iv(a, 2); }

// the fade polynomial is increasing on the whole line (its derivative is 30 t^2 (t - 1)^2)
double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

// (the loops over cells below step doubles by 1: not beyond 2^50)
bool huge(const Interval x[3]) {
    for (int k = 0; k < 3; k++)
        if (!(std::fabs(x[k].lo) < 0x1p50 && std::fabs(x[k].hi) < 0x1p50)) return true;
    return false;
}

Interval perlin_iv(const Interval x[3], int seed) {
    const double B = ISF_PERLIN_BOUND + kNoiseErr;
    if (huge(x)) return {-B, B};
    double cells = 1;
    for (int k = 0; k < 3; k++) cells *= std::floor(x[k].hi) - std::floor(x[k].lo) + 1;
    if (!(cells <= 27)) return {-B, B};
    Interval r{INFINITY, -INFINITY};
    for (double X = std::floor(x[0].lo); X <= std::floor(x[0].hi); X += 1)
        for (double Y = std::floor(x[1].lo); Y <= std::floor(x[1].hi); Y += 1)
            for (double Z = std::floor(x[2].lo); Z <= std::floor(x[2].hi); Z += 1) {
                double g[8][3];
                isf_perlin_cell_gradients(int64_t(X), int64_t(Y), int64_t(Z), seed, g);
                Interval t[3] = {sub(x[0], cst(X)), sub(x[1], cst(Y)), sub(x[2], cst(Z))};
                Interval f[3];
                for (int k = 0; k < 3; k++) f[k] = make(fade(t[k].lo), fade(t[k].hi), 4);
                Interval a[8];
                for (int c = 0; c < 8; c++) {
                    Interval acc = cst(0);
                    for (int k = 0; k < 3; k++)
                        if (g[c][k] != 0) acc = add(acc, mul(cst(g[c][k]), sub(t[k], cst((c >> k) & 1))));
                    a[c] = acc;
                }
                auto lerp = [](Interval u, Interval p, Interval q) { return add(p, mul(u, sub(q, p))); };
                Interval l0 = lerp(f[0], a[0], a[1]), l1 = lerp(f[0], a[2], a[3]), l2 = lerp(f[0], a[4], a[5]),
                         l3 = lerp(f[0], a[6], a[7]);
                Interval m = lerp(f[2], lerp(f[1], l0, l1), lerp(f[1], l2, l3));
                r = r.lo > r.hi ? m : hull(r, m);
            }
    r = make(r.lo - kNoiseErr, r.hi + kNoiseErr);
    return {std::max(r.lo, -B), std::min(r.hi, B)};
}

Interval sparse_iv(const Interval x[3], int seed) {
    const double S = ISF_SPARSE_SCALE * 27 * ISF_SPARSE_IMPULSES + kNoiseErr;
    if (huge(x)) return {-S, S};
    for (int k = 0; k < 3; k++)
        if (!(x[k].hi - x[k].lo < 8)) return {-S, S};
    Interval sum = cst(0);
    for (double X = std::floor(x[0].lo - 1); X <= std::floor(x[0].hi + 1); X += 1)
        for (double Y = std::floor(x[1].lo - 1); Y <= std::floor(x[1].hi + 1); Y += 1)
            for (double Z = std::floor(x[2].lo - 1); Z <= std::floor(x[2].hi + 1); Z += 1) {
                double q[ISF_SPARSE_IMPULSES][3], w[ISF_SPARSE_IMPULSES];
                isf_sparse_impulses(int64_t(X), int64_t(Y), int64_t(Z), seed, q, w);
                for (int m = 0; m < ISF_SPARSE_IMPULSES; m++) {
                    q[m][0] += X, q[m][1] += Y, q[m][2] += Z; // (absolute: fine below 2^50)
                    Interval d2 = add(add(square(sub(x[0], cst(q[m][0]))), square(sub(x[1], cst(q[m][1])))),
                                      square(sub(x[2], cst(q[m][2]))));
                    if (d2.lo >= 1) continue;
                    // max(0, 1 - s)^3 is decreasing in s
                    auto k = [](double s) { return s >= 1 ? 0.0 : (1 - s) * (1 - s) * (1 - s); };
                    Interval kk = make(k(d2.hi), k(std::max(d2.lo, 0.0)), 4);
                    kk.lo = std::max(kk.lo, 0.0);
                    sum = add(sum, mul(cst(w[m]), kk));
                }
            }
    sum = mul(cst(ISF_SPARSE_SCALE), sum);
    return make(sum.lo - kNoiseErr, sum.hi + kNoiseErr);
}

Interval worley_iv(const Interval x[3], int which, int seed) {
    double B = which == ISF_WORLEY_F1 ? ISF_WORLEY_F1_BOUND : ISF_WORLEY_F2_BOUND;
    if (huge(x)) return {-kNoiseErr, B + kNoiseErr};
    for (int k = 0; k < 3; k++)
        if (!(x[k].hi - x[k].lo < 8)) return {-kNoiseErr, B + kNoiseErr};
    // candidates: every point within 3 (F2 <= sqrt 6 < 3) of the box
    Interval m1{INFINITY, INFINITY}, m2{INFINITY, INFINITY};
    for (double X = std::floor(x[0].lo - 3); X <= std::floor(x[0].hi + 3); X += 1)
        for (double Y = std::floor(x[1].lo - 3); Y <= std::floor(x[1].hi + 3); Y += 1)
            for (double Z = std::floor(x[2].lo - 3); Z <= std::floor(x[2].hi + 3); Z += 1) {
                double q[3];
                isf_worley_point(int64_t(X), int64_t(Y), int64_t(Z), seed, q);
                q[0] += X, q[1] += Y, q[2] += Z; // (absolute: fine below 2^50)
                Interval d2 = add(add(square(sub(x[0], cst(q[0]))), square(sub(x[1], cst(q[1])))), square(sub(x[2], cst(q[2]))));
                Interval d = make(std::sqrt(std::max(d2.lo, 0.0)), std::sqrt(std::max(d2.hi, 0.0)));
                d.lo = std::max(d.lo, 0.0);
                // second minimum: min(m2, max(m1, d)); minimum: min(m1, d)
                Interval mx{std::max(m1.lo, d.lo), std::max(m1.hi, d.hi)};
                m2 = {std::min(m2.lo, mx.lo), std::min(m2.hi, mx.hi)};
                m1 = {std::min(m1.lo, d.lo), std::min(m1.hi, d.hi)};
            }
    Interval r = which == ISF_WORLEY_F1 ? m1 : which == ISF_WORLEY_F2 ? m2 : sub(m2, m1);
    r = make(r.lo - kNoiseErr, r.hi + kNoiseErr);
    return {std::max(r.lo, which == ISF_WORLEY_F2F1 ? -kNoiseErr : 0.0), std::min(r.hi, B + kNoiseErr)};
}

// (flo, fhi: FractalLod's footprints; an octave dropped over all of them is its mean, one dropped over
// part of them its term's interval and the mean together; isf_fractal_lod)
Interval fractal_iv(const Interval x[3], int kind, int octaves, double lac, double gain, int seed, double flo = 0,
                    double fhi = 0) {
    Interval sum = cst(0);
    double amp = 1, freq = 1;
    double mean = kind == ISF_FRACTAL_TURBULENCE ? ISF_PERLIN_MEAN_ABS : kind == ISF_FRACTAL_RIDGED ? ISF_PERLIN_MEAN_RIDGED : 0;
    for (int i = 0; i < octaves; i++) {
        bool drop_lo = freq * flo > 1, drop_hi = freq * fhi > 1;
        if (drop_lo && drop_hi) {
            sum = add(sum, make(amp * mean, amp * mean));
            amp *= gain;
            freq *= lac;
            continue;
        }
        Interval q[3];
        for (int k = 0; k < 3; k++) q[k] = mul(cst(freq), x[k]);
        Interval n = perlin_iv(q, seed + i);
        Interval term = n;
        if (kind == ISF_FRACTAL_TURBULENCE || kind == ISF_FRACTAL_RIDGED) {
            Interval a = n.lo >= 0 ? n : n.hi <= 0 ? Interval{-n.hi, -n.lo} : Interval{0, std::max(-n.lo, n.hi)};
            term = kind == ISF_FRACTAL_TURBULENCE ? a : square(sub(cst(1), a));
        }
        if (drop_lo || drop_hi) term = {std::min(term.lo, mean), std::max(term.hi, mean)};
        sum = add(sum, mul(cst(amp), term));
        amp *= gain;
        freq *= lac;
    }
    return sum;
}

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
        case Op::LodDepth: {
            const double* g = params + n.iarg;
            r = g[0] == 0 && g[1] == 0 && g[2] == 0 && g[3] == 0
                    ? cst(0)
                    : mul(cst(lod_stretch(n, params)), sub(add(add(mul(cst(g[0]), xyz[0]), mul(cst(g[1]), xyz[1])), mul(cst(g[2]), xyz[2])), cst(g[3])));
            break;
        }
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
        case Op::Perlin:
        case Op::Sparse:
        case Op::Worley:
        case Op::Fractal:
        case Op::FractalLod: {
            Interval box[3] = {a, b, c};
            bool finite = true;
            for (const Interval& iv : box) finite &= std::isfinite(iv.lo) && std::isfinite(iv.hi);
            if (!finite) {
                r = n.op == Op::Perlin ? Interval{-ISF_PERLIN_BOUND - kNoiseErr, ISF_PERLIN_BOUND + kNoiseErr} : kWhole;
                whole_in = false;
                break;
            }
            switch (n.op) {
            case Op::Perlin: r = perlin_iv(box, n.iarg); break;
            case Op::Sparse: r = sparse_iv(box, n.iarg); break;
            case Op::Worley: r = worley_iv(box, n.kind, n.iarg); break;
            case Op::FractalLod: {
                Interval f = v[n.d];
                if (std::isnan(f.lo) || std::isnan(f.hi)) f = kWhole;
                r = fractal_iv(box, n.kind, n.count, n.value, n.value2, n.iarg, f.lo, f.hi);
                break;
            }
            default: r = fractal_iv(box, n.kind, n.count, n.value, n.value2, n.iarg);
            }
            whole_in = false;
            break;
        }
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
