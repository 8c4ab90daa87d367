// Proofs of the constants of isf/noise.h for improved noise: by interval branch and bound over the
// unit lattice cell, for every choice of the eight corner gradients at once.  Inside a lattice cell
// n(t) = sum over corners c of w_c(t) (g_c . (t - c)), with w_c a product of fade functions and g_c
// one of Perlin's 12 gradients.  The weights and their derivatives do not depend on the gradients, so
// a bound of each corner's term over all 12 gradients, summed over the corners, bounds n (and each of
// its derivatives) for every assignment.  Interval arithmetic with outward rounding makes each box's
// bound rigorous; the search splits boxes until the largest upper bound is within 1% of a value
// attained (or 60000 splits), and the constant in the header must be at least that upper bound.
#include "support.hpp"

#include "isf/noise.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <queue>

namespace {

struct Iv {
    double lo, hi;
};
Iv widen(double lo, double hi) { return {std::nextafter(lo, -INFINITY), std::nextafter(hi, INFINITY)}; }
Iv operator+(Iv a, Iv b) { return widen(a.lo + b.lo, a.hi + b.hi); }
Iv operator-(Iv a, Iv b) { return widen(a.lo - b.hi, a.hi - b.lo); }
Iv operator*(Iv a, Iv b) {
    double p[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
    return widen(*std::min_element(p, p + 4), *std::max_element(p, p + 4));
}
Iv operator*(double c, Iv a) { return c >= 0 ? widen(c * a.lo, c * a.hi) : widen(c * a.hi, c * a.lo); }
Iv neg(Iv a) { return {-a.hi, -a.lo}; }
double absmax(Iv a) { return std::max(std::fabs(a.lo), std::fabs(a.hi)); }

// fade f(t) = 6t^5 - 15t^4 + 10t^3, increasing on [0, 1]
double f(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
Iv F(Iv t) { return widen(f(t.lo), f(t.hi)); }
// f'(t) = 30 t^2 (1 - t)^2: increasing on [0, 1/2], decreasing after
double df(double t) { return 30 * t * t * (1 - t) * (1 - t); }
Iv DF(Iv t) {
    double a = df(t.lo), b = df(t.hi);
    double hi = (t.lo <= 0.5 && t.hi >= 0.5) ? df(0.5) : std::max(a, b);
    return widen(std::min(a, b), hi);
}
// f''(t) = 60 t (2t - 1)(t - 1): the natural interval extension
Iv DDF(Iv t) {
    Iv one{1, 1};
    return 60.0 * (t * ((2.0 * t) - one) * (t - one));
}

// f'''(t) = 60 (6t^2 - 6t + 1): the natural interval extension
Iv DDDF(Iv t) {
    Iv one{1, 1};
    return 60.0 * ((6.0 * (t * t) - 6.0 * t) + one);
}

const int kGrad = 12;
double G[kGrad][3];
void init_gradients() {
    // the 12 distinct gradients of isf_perlin_gradient's 16 cases
    int n = 0;
    for (int h = 0; h < 16 && n < 12; h++) {
        double g[3];
        isf_perlin_gradient(h, g);
        bool seen = false;
        for (int k = 0; k < n; k++) seen |= G[k][0] == g[0] && G[k][1] == g[1] && G[k][2] == g[2];
        if (!seen) std::copy(g, g + 3, G[n++]);
    }
    REQUIRE(n == 12);
}

enum What { Value, GradX, HessXX, HessXY, ThirdXXX, ThirdXXY, ThirdXYZ };

// An upper bound of the quantity over the box t (all gradient choices).
double upper(What what, const Iv t[3]) {
    Iv w1[3], w0[3], d1[3], d0[3], dd1[3], dd0[3], ddd1[3], ddd0[3];
    for (int k = 0; k < 3; k++) {
        Iv fk = F(t[k]), dk = DF(t[k]), ddk = DDF(t[k]), dddk = DDDF(t[k]);
        ddd1[k] = dddk, ddd0[k] = neg(dddk);
        w1[k] = fk;                  // weight of corner coordinate 1
        w0[k] = Iv{1, 1} - fk;       // of corner coordinate 0
        d1[k] = dk, d0[k] = neg(dk); // their derivatives
        dd1[k] = ddk, dd0[k] = neg(ddk);
    }
    double total = 0;
    for (int c = 0; c < 8; c++) {
        int cb[3] = {c & 1, (c >> 1) & 1, (c >> 2) & 1};
        Iv w[3], dw[3], ddw[3], dddw[3], off[3];
        for (int k = 0; k < 3; k++) {
            dddw[k] = cb[k] ? ddd1[k] : ddd0[k];
            w[k] = cb[k] ? w1[k] : w0[k];
            dw[k] = cb[k] ? d1[k] : d0[k];
            ddw[k] = cb[k] ? dd1[k] : dd0[k];
            off[k] = t[k] - Iv{double(cb[k]), double(cb[k])};
        }
        Iv W = w[0] * w[1] * w[2];
        Iv Wx = dw[0] * w[1] * w[2], Wy = w[0] * dw[1] * w[2];
        Iv Wxx = ddw[0] * w[1] * w[2], Wxy = dw[0] * dw[1] * w[2];
        Iv Wxz = dw[0] * w[1] * dw[2], Wyz = w[0] * dw[1] * dw[2];
        Iv Wxxx = dddw[0] * w[1] * w[2], Wxxy = ddw[0] * dw[1] * w[2], Wxyz = dw[0] * dw[1] * dw[2];
        double best = 0;
        for (int g = 0; g < kGrad; g++) {
            Iv dot = (G[g][0] * off[0] + G[g][1] * off[1]) + G[g][2] * off[2];
            Iv term;
            switch (what) {
            case Value: term = W * dot; break;
            case GradX: term = Wx * dot + G[g][0] * W; break;
            case HessXX: term = Wxx * dot + (2.0 * G[g][0]) * Wx; break;
            case HessXY: term = Wxy * dot + G[g][1] * Wx + G[g][0] * Wy; break;
            // the third derivatives of W (g . (t - c)): d3W dot + the second derivatives of W times g
            case ThirdXXX: term = Wxxx * dot + (3.0 * G[g][0]) * Wxx; break;
            case ThirdXXY: term = Wxxy * dot + G[g][1] * Wxx + (2.0 * G[g][0]) * Wxy; break;
            case ThirdXYZ: term = (Wxyz * dot + G[g][2] * Wxy) + (G[g][1] * Wxz + G[g][0] * Wyz); break;
            }
            best = std::max(best, absmax(term));
        }
        total += best;
    }
    return std::nextafter(total * (1 + 1e-15), INFINITY);
}

// The quantity at the point t (a value attained, for the lower end of the search): the same sum of
// per-corner maxima, which one assignment of gradients attains at this point.
double at_point(What what, const double t[3]) {
    Iv b[3] = {{t[0], t[0]}, {t[1], t[1]}, {t[2], t[2]}};
    return upper(what, b) * (1 - 1e-12);
}

struct Box {
    Iv t[3];
    double up;
    bool operator<(const Box& o) const { return up < o.up; }
};

// [attained, proven upper bound] of the sup over [0, 1]^3.  Symmetry: t_k -> 1 - t_k maps the corners
// onto each other and the gradient set onto itself (it is closed under changing the sign of a
// component), and only flips signs of the quantities, whose absolute values are bounded: so the
// sup over [0, 1/2]^3 is the sup over the cell.
std::pair<double, double> sup(What what) {
    std::priority_queue<Box> q;
    Box root{{{0, 0.5}, {0, 0.5}, {0, 0.5}}, 0};
    root.up = upper(what, root.t);
    q.push(root);
    double lower = 0;
    for (int it = 0; it < 60000 && !q.empty(); it++) {
        Box b = q.top();
        if (b.up <= lower * 1.01) break;
        q.pop();
        int k = 0;
        for (int i = 1; i < 3; i++)
            if (b.t[i].hi - b.t[i].lo > b.t[k].hi - b.t[k].lo) k = i;
        double mid = 0.5 * (b.t[k].lo + b.t[k].hi);
        for (int side = 0; side < 2; side++) {
            Box c = b;
            if (side) c.t[k].lo = mid;
            else c.t[k].hi = mid;
            double ctr[3] = {0.5 * (c.t[0].lo + c.t[0].hi), 0.5 * (c.t[1].lo + c.t[1].hi), 0.5 * (c.t[2].lo + c.t[2].hi)};
            lower = std::max(lower, at_point(what, ctr));
            c.up = upper(what, c.t);
            q.push(c);
        }
    }
    return {lower, q.empty() ? lower : q.top().up};
}

} // namespace

TEST_CASE("Perlin's permutation is a permutation of 0..255", "[property][noise]") {
    const uint32_t* p = isf_perlin_permutation();
    std::vector<int> seen(256, 0);
    for (int i = 0; i < 256; i++) seen[p[i]]++;
    for (int i = 0; i < 256; i++) CHECK(seen[i] == 1);
}

TEST_CASE("Improved noise's bounds in isf/noise.h are proven", "[property][noise][bounds]") {
    init_gradients();
    auto v = sup(Value);
    auto gx = sup(GradX);
    auto hxx = sup(HessXX);
    auto hxy = sup(HessXY);
    // by symmetry of the gradient set and the lattice, every component has the bound of x
    double L = std::sqrt(3.0) * gx.second;
    double H = std::sqrt(3 * hxx.second * hxx.second + 6 * hxy.second * hxy.second); // Frobenius >= 2-norm
    WARN("value sup in [" << v.first << ", " << v.second << "]; d/dx in [" << gx.first << ", " << gx.second
                          << "] -> Lipschitz " << L << "; d2/dx2 <= " << hxx.second << ", d2/dxdy <= " << hxy.second
                          << " -> Hessian " << H);
    CHECK(v.second <= ISF_PERLIN_BOUND);
    CHECK(L <= ISF_PERLIN_LIPSCHITZ);
    CHECK(H <= ISF_PERLIN_HESSIAN);
    // and they are not wildly loose: each within 10% (Lipschitz and Hessian: the component bounds
    // combined) of what is attained
    CHECK(ISF_PERLIN_BOUND <= 1.1 * v.first);
    CHECK(ISF_PERLIN_LIPSCHITZ <= 1.1 * std::sqrt(3.0) * gx.first);
    CHECK(ISF_PERLIN_HESSIAN <= 1.1 * std::sqrt(3 * hxx.first * hxx.first + 6 * hxy.first * hxy.first));
}

TEST_CASE("Improved noise's third-derivative bounds in isf/noise.h are proven", "[property][noise][bounds]") {
    // the remainder of the second-order form (isf_raa_perlin): by the symmetries of the gradient set
    // (signs and permutations of the components) and of the lattice, every d3/dxi3 has the bound of
    // d3/dx3, every d3/dxi2 dxj that of d3/dx2 dy, and d3/dx dy dz its own
    init_gradients();
    auto xxx = sup(ThirdXXX);
    auto xxy = sup(ThirdXXY);
    auto xyz = sup(ThirdXYZ);
    WARN("d3/dx3 in [" << xxx.first << ", " << xxx.second << "]; d3/dx2dy in [" << xxy.first << ", " << xxy.second
                       << "]; d3/dxdydz in [" << xyz.first << ", " << xyz.second << "]");
    CHECK(xxx.second <= ISF_PERLIN_THIRD_III);
    CHECK(xxy.second <= ISF_PERLIN_THIRD_IIJ);
    CHECK(xyz.second <= ISF_PERLIN_THIRD_IJK);
    CHECK(ISF_PERLIN_THIRD_III <= 1.1 * xxx.first);
    CHECK(ISF_PERLIN_THIRD_IIJ <= 1.1 * xxy.first);
    CHECK(ISF_PERLIN_THIRD_IJK <= 1.1 * xyz.first);
}

namespace {

// Sparse convolution noise: at a point with offset t in its cell, the impulses that reach it lie in
// the 27 cells around (offsets -1, 0, 1 per axis), each within its cell anywhere, so
// |n| <= SCALE * IMPULSES * S(t) with S(t) = sum over those cells of (1 - dist(t, cell)^2)^3 (0 when
// the distance is 1 or more).  An upper bound of S over a box of t: each distance at least its value
// at the box's nearest point (per axis).
double sparse_upper(const Iv t[3]) {
    double s = 0;
    for (int a = -1; a <= 1; a++)
        for (int b = -1; b <= 1; b++)
            for (int c = -1; c <= 1; c++) {
                const int off[3] = {a, b, c};
                Iv d2{0, 0};
                for (int k = 0; k < 3; k++) {
                    // the distance from [t.lo, t.hi] to the cell [off, off + 1]: at least e
                    double e = t[k].lo > off[k] + 1 ? t[k].lo - (off[k] + 1) : t[k].hi < off[k] ? off[k] - t[k].hi : 0;
                    Iv ee = Iv{e, e} * Iv{e, e};
                    d2 = d2 + ee;
                }
                Iv one{1, 1};
                Iv r = one - d2;
                if (r.hi <= 0) continue;
                Iv rr{0, std::min(1.0, r.hi)};
                s = (Iv{s, s} + rr * rr * rr).hi;
            }
    return s;
}

} // namespace

TEST_CASE("Sparse convolution noise's bound in isf/noise.h is proven", "[property][noise][bounds]") {
    // symmetry t_k -> 1 - t_k maps the 27 cells onto themselves: search [0, 1/2]^3
    std::priority_queue<Box> q;
    Box root{{{0, 0.5}, {0, 0.5}, {0, 0.5}}, 0};
    root.up = sparse_upper(root.t);
    q.push(root);
    double lower = 0;
    int it = 0;
    for (; it < 200000 && !q.empty(); it++) {
        Box b = q.top();
        if (b.up <= lower * 1.001) break;
        q.pop();
        int k = 0;
        for (int i = 1; i < 3; i++)
            if (b.t[i].hi - b.t[i].lo > b.t[k].hi - b.t[k].lo) k = i;
        double mid = 0.5 * (b.t[k].lo + b.t[k].hi);
        for (int side = 0; side < 2; side++) {
            Box c = b;
            if (side) c.t[k].lo = mid;
            else c.t[k].hi = mid;
            // attained (a lower bound of the sup): S at the box's lowest corner, a point
            Iv pt[3] = {{c.t[0].lo, c.t[0].lo}, {c.t[1].lo, c.t[1].lo}, {c.t[2].lo, c.t[2].lo}};
            lower = std::max(lower, sparse_upper(pt) * (1 - 1e-12));
            c.up = sparse_upper(c.t);
            q.push(c);
        }
    }
    double proven = q.empty() ? lower : q.top().up;
    WARN("sparse: S sup in [" << lower << ", " << proven << "] after " << it << " splits");
    REQUIRE(!q.empty());
    CHECK(q.top().up <= lower * 1.001); // the search converged
    CHECK(ISF_SPARSE_SCALE * ISF_SPARSE_IMPULSES * proven <= ISF_SPARSE_BOUND);
    CHECK(ISF_SPARSE_BOUND <= 1.01 * ISF_SPARSE_SCALE * ISF_SPARSE_IMPULSES * lower);
}
