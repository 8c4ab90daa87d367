// The hull beside every affine form (isf/raa.h): what an affine form alone cannot say, and what the
// old representation got wrong.  Each case here failed before the hull: a sum of exponentials whose
// range crossed zero (so its log fell to log(DBL_MIN)), an exp overflow that was top instead of a
// half-line, the two-sphere log-sum-exp blend whose range was [-53.8, 73.5] where the function varies by
// 0.27.  The per-operation soundness of the representation (narrowed hulls, half-lines) is in
// raa_ops_test.cpp; kernels built from it are sampled here too.
#include "random_graph.hpp"
#include "support.hpp"

#include "isf/raa.h"

#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>

using namespace isf;
using namespace isf::test;

namespace {

isf_raa affine(double c, double u, double v = 0, double t = 0, double k = 0) {
    isf_raa x;
    isf_raa_make(&x, c, u, v, t, k);
    return x;
}
void range(const isf_raa& x, double& lo, double& hi) { isf_raa_range(&x, &lo, &hi); }

// Samples of f over the box of half-width h about c (corners, centre, a grid): its [min, max].
void sampled(const Kernels& k, const double* params, const double c[3], double h, double& lo, double& hi) {
    lo = INFINITY;
    hi = -INFINITY;
    for (int i = 0; i <= 6; i++)
        for (int j = 0; j <= 6; j++)
            for (int l = 0; l <= 6; l++) {
                double p[3] = {c[0] + h * (i / 3.0 - 1), c[1] + h * (j / 3.0 - 1), c[2] + h * (l / 3.0 - 1)};
                double v = k.value(p, params);
                lo = std::fmin(lo, v);
                hi = std::fmax(hi, v);
            }
}

isf_raa over_box(const Kernels& k, const double* params, const double c[3], double h) {
    isf_raa xyz[3] = {affine(c[0], h), affine(c[1], 0, h), affine(c[2], 0, 0, h)};
    isf_raa z;
    k.raa(xyz, params, &z);
    return z;
}

} // namespace

TEST_CASE("Hull: a sum of exponentials stays positive, and its log bounded", "[property][hull]") {
    // e^x + e^-x over x in [-3, 3]: the affine forms' slopes cancel, their errors add, and the affine
    // sum alone is [-1.4, 20.1]
    isf_raa x = affine(0, 3), nx, e1, e2, s, l;
    isf_raa_neg(&nx, &x);
    isf_raa_exp(&e1, &x);
    isf_raa_exp(&e2, &nx);
    isf_raa_add(&s, &e1, &e2);
    double lo, hi;
    range(s, lo, hi);
    INFO("e^x + e^-x over [-3, 3]: [" << lo << ", " << hi << "]");
    CHECK(lo >= 2 * std::exp(-3.0) * (1 - 1e-12));
    CHECK(hi <= 2 * std::exp(3.0) * (1 + 1e-12));
    CHECK(!isf_raa_may_contain_zero(&s));
    isf_raa_log(&l, &s);
    range(l, lo, hi);
    INFO("its log: [" << lo << ", " << hi << "]");
    CHECK(lo >= std::log(2 * std::exp(-3.0)) - 1e-9);
    CHECK(hi <= std::log(2 * std::exp(3.0)) + 1e-9);
    // a division by the sum is defined too (no 0 in the divisor)
    isf_raa one = affine(1, 0), q;
    isf_raa_div(&q, &one, &s);
    range(q, lo, hi);
    CHECK(std::isfinite(lo));
    CHECK(std::isfinite(hi));
    CHECK(lo > 0);
}

TEST_CASE("Hull: an exp that overflows is a half-line, not top", "[property][hull]") {
    isf_raa x = affine(712, 5), e, one = affine(1, 0), d, l, dd;
    isf_raa_exp(&e, &x); // exp over [707, 717]: +inf above 709.78
    double lo, hi;
    range(e, lo, hi);
    CHECK(!isf_raa_is_top(&e));
    CHECK(!isf_raa_affine_ok(&e));
    CHECK(lo >= std::exp(707.0) * (1 - 1e-12));
    CHECK(hi == INFINITY);
    CHECK(isf_raa_radius(&e) == INFINITY);
    // exp(x) - 1 > 0 over the whole cell: a cell there can be excluded
    isf_raa_sub(&d, &e, &one);
    CHECK(!isf_raa_may_contain_zero(&d));
    // log(exp(x)) is the half-line [707, inf] too (the point kernel's log(inf) is inf)
    isf_raa_log(&l, &e);
    range(l, lo, hi);
    CHECK(lo >= 707 - 1e-9);
    CHECK(hi == INFINITY);
    // inf - inf may be NaN: that, and only that, is top
    isf_raa_sub(&dd, &e, &e);
    CHECK(isf_raa_is_top(&dd));
    // and the other side: -exp(x) is (-inf, -e^707]
    isf_raa n;
    isf_raa_neg(&n, &e);
    range(n, lo, hi);
    CHECK(lo == -INFINITY);
    CHECK(hi <= -std::exp(707.0) * (1 - 1e-12));
}

TEST_CASE("Hull: the range is the intersection, and decisions use it", "[property][hull]") {
    // an affine form over [-1, 3] whose hull says [0.5, 2]
    isf_raa x = affine(1, 2);
    x.lo = 0.5;
    x.hi = 2;
    double lo, hi;
    range(x, lo, hi);
    CHECK(lo == 0.5);
    CHECK(hi == 2);
    CHECK(!isf_raa_may_contain_zero(&x));
    CHECK(isf_raa_radius(&x) <= 0.75 * (1 + 1e-12));
    // sqrt and log take their domain from it: no clamping at 0 / DBL_MIN
    isf_raa s, l, r, m, c, zero = affine(0, 0);
    isf_raa_sqrt(&s, &x);
    range(s, lo, hi);
    CHECK(lo >= std::sqrt(0.5) - 1e-12);
    CHECK(hi <= std::sqrt(2.0) + 1e-12);
    isf_raa_log(&l, &x);
    range(l, lo, hi);
    CHECK(lo >= std::log(0.5) - 1e-12);
    isf_raa_recip(&r, &x); // the affine range holds 0; the hull does not
    CHECK(!isf_raa_is_top(&r));
    range(r, lo, hi);
    CHECK(lo >= 0.5 - 1e-12);
    CHECK(hi <= 2 + 1e-12);
    // min(x, 0) is decided: 0 lies below every value
    isf_raa_min(&m, &x, &zero);
    range(m, lo, hi);
    CHECK(lo == 0);
    CHECK(hi == 0);
    // x < 0 is decided false; x > 0 true
    isf_raa_lt(&c, &x, &zero);
    CHECK((c.c == 0 && c.k == 0));
    isf_raa_gt(&c, &x, &zero);
    CHECK((c.c == 1 && c.k == 0));
    // x - x keeps the affine correlation: exactly 0 up to rounding, though the hulls alone give [-1.5, 1.5]
    isf_raa d;
    isf_raa_sub(&d, &x, &x);
    range(d, lo, hi);
    CHECK(hi - lo < 1e-12);
}

TEST_CASE("Hull: the two-sphere log-sum-exp blend has a tight range", "[property][hull]") {
    const char* src = "let d1 = sphere(translate(p, [-0.6, 0, 0]), 0.5);\n"
                      "let d2 = sphere(translate(p, [0.6, 0, 0]), 0.5);\n"
                      "surface = -log(exp(-11 * d1) + exp(-11 * d2)) / 11;\n";
    auto fr = compile_ok(src);
    std::vector<double> params = default_params(fr->graph);
    Interpreter in(fr->graph);
    for (Jit::Cpu cpu : both_cpus) {
        INFO(cpu_name(cpu));
        Kernels k = kernels(fr->graph, cpu);
        // the box of half-width 0.1 about (0, 0.9, 0), where f = 0.52 and |grad f| <= 1: before the
        // hull, [-53.8, 73.5]
        const double c[3] = {0, 0.9, 0};
        isf_raa z = over_box(k, params.data(), c, 0.1);
        double lo, hi, slo, shi;
        range(z, lo, hi);
        sampled(k, params.data(), c, 0.1, slo, shi);
        INFO("range [" << lo << ", " << hi << "], samples [" << slo << ", " << shi << "]");
        CHECK(lo <= slo);
        CHECK(shi <= hi);
        CHECK(hi - lo <= 2 * (shi - slo));
        // random boxes of the blend: sound, and never top
        Rng rng(42);
        long tops = 0;
        for (int i = 0; i < 400; i++) {
            double cc[3] = {uniform(rng, -1.5, 1.5), uniform(rng, -1, 1), uniform(rng, -1, 1)};
            double h = log_uniform(rng, 1e-3, 0.3);
            isf_raa zz = over_box(k, params.data(), cc, h);
            isf_raa xyz[3] = {affine(cc[0], h), affine(cc[1], 0, h), affine(cc[2], 0, 0, h)};
            isf_raa zi = in.raa(xyz, params.data());
            // the JIT runs the same rules as the interpreter: the same value, coefficient for coefficient
            CHECK((zz.c == zi.c && zz.u == zi.u && zz.v == zi.v && zz.t == zi.t && zz.k == zi.k && zz.lo == zi.lo &&
                   zz.hi == zi.hi));
            tops += isf_raa_is_top(&zz);
            range(zz, lo, hi);
            sampled(k, params.data(), cc, h, slo, shi);
            if (!(lo <= slo && shi <= hi)) FAIL_CHECK("box " << i << ": range [" << lo << ", " << hi << "], samples [" << slo << ", " << shi << "]");
        }
        CHECK(tops == 0);
        jit(cpu).release(k.handle);
    }
}

TEST_CASE("Hull: where f overflows to +inf, cells are excluded", "[property][hull]") {
    auto fr = compile_ok("surface = exp(1000 * (length(p) - 1)) - 1;");
    std::vector<double> params = default_params(fr->graph);
    Kernels k = kernels(fr->graph);
    // |p| in about [1.8, 2.2]: exp overflows there (f = +inf); before the hull, top
    const double c[3] = {2, 0, 0};
    isf_raa z = over_box(k, params.data(), c, 0.1);
    CHECK(!isf_raa_is_top(&z));
    CHECK(!isf_raa_may_contain_zero(&z));
    double lo, hi;
    range(z, lo, hi);
    CHECK(lo > 1e300);
    CHECK(hi == INFINITY);
    // a box across the surface still may hold it
    const double c2[3] = {1, 0, 0};
    isf_raa z2 = over_box(k, params.data(), c2, 0.01);
    CHECK(isf_raa_may_contain_zero(&z2));
    jit().release(k.handle);
}
