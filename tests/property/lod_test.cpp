// The level of detail of the fractal sums (isf/noise.h, docs/renderer.md "Level of detail"): without a
// cut the doubles are the exact sums', bit for bit; with one, the point function is the sum of the kept
// octaves plus the dropped ones' mean; its rAA form encloses it over a region and a range of footprints
// together; the cut of a narrower range of footprints keeps and drops at least as much; the means are
// Perlin's.  (The batches against the rule: raa_lanes_test.cpp; the compiler's pass: unit/lod_test.cpp.)
#include "random_graph.hpp"
#include "support.hpp"

#include "isf/noise.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace isf::test;

namespace {

const int kKinds[3] = {ISF_FRACTAL_FBM, ISF_FRACTAL_TURBULENCE, ISF_FRACTAL_RIDGED};
double kind_mean(int kind) {
    return kind == ISF_FRACTAL_TURBULENCE ? ISF_PERLIN_MEAN_ABS : kind == ISF_FRACTAL_RIDGED ? ISF_PERLIN_MEAN_RIDGED : 0.0;
}


} // namespace

TEST_CASE("Level of detail: the dropped octaves' means are Perlin's", "[property][noise][lod]") {
    Rng rng(404);
    const long n = 2000000;
    double sa = 0, sr = 0;
    for (long i = 0; i < n; i++) {
        double p[3] = {uniform(rng, -300, 300), uniform(rng, -300, 300), uniform(rng, -300, 300)};
        double v = isf_perlin(p, int(i % 7), nullptr), r = 1 - std::fabs(v);
        sa += std::fabs(v);
        sr += r * r;
    }
    INFO("mean |n| " << sa / n << ", mean (1 - |n|)^2 " << sr / n);
    // the sampling error is about 1e-4 here; the constants have four digits
    CHECK(std::fabs(sa / n - ISF_PERLIN_MEAN_ABS) < 1e-3);
    CHECK(std::fabs(sr / n - ISF_PERLIN_MEAN_RIDGED) < 1e-3);
}

TEST_CASE("Level of detail: without a cut, the exact sums' doubles", "[property][noise][lod]") {
    Rng rng(405);
    long checked = 0;
    for (int round = 0; round < 3000; round++) {
        int kind = kKinds[round % 3], octaves = 1 + uniform_int(rng, 0, 15);
        double lac = round % 2 ? 2.0 : 1.87, gain = round % 2 ? 0.5 : 0.63;
        // footprints that drop nothing: none, one finer than the finest octave, negative (behind the eye), NaN
        double finest = std::pow(lac, octaves);
        double fs[4] = {0.0, 0.5 / finest, -uniform(rng, 0, 10), NAN};
        double p[3] = {uniform(rng, -40, 40), uniform(rng, -40, 40), uniform(rng, -40, 40)};
        double g0[3], v0 = isf_fractal(p, kind, octaves, lac, gain, 3, g0);
        for (double F : fs) {
            double g1[3], v1 = isf_fractal_lod(p, F, kind, octaves, lac, gain, 3, g1);
            REQUIRE(same_double(v0, v1));
            for (int k = 0; k < 3; k++) REQUIRE(same_double(g0[k], g1[k]));
        }
        // and the rAA form, for footprints that drop nothing anywhere in their range
        isf_raa cell[3], f, a, b;
        random_cell(rng, 40, log_uniform(rng, 1e-6, 3), cell);
        isf_raa_make(&f, 0.25 / finest, 0.2 / finest, 0, 0.05 / finest, 0);
        if (round % 3 == 0) isf_raa_const(&f, 0.0);
        isf_raa_fractal(&a, &cell[0], &cell[1], &cell[2], kind, octaves, lac, gain, 3);
        isf_raa_fractal_lod(&b, &cell[0], &cell[1], &cell[2], &f, kind, octaves, lac, gain, 3);
        REQUIRE(same_raa_bits(a, b));
        checked++;
    }
    CHECK(checked == 3000);
}

TEST_CASE("Level of detail: the point function keeps the octaves no finer than the footprint", "[property][noise][lod]") {
    Rng rng(406);
    for (int round = 0; round < 2000; round++) {
        int kind = kKinds[round % 3], octaves = 12;
        // F = 2^-k (lacunarity 2): octave i (frequency 2^i) is kept where 2^i * 2^-k <= 1, i <= k
        int k = uniform_int(rng, 0, 14);
        double F = std::ldexp(1.0, -k);
        double p[3] = {uniform(rng, -40, 40), uniform(rng, -40, 40), uniform(rng, -40, 40)};
        int kept = std::min(k + 1, octaves);
        double gk[3], want = isf_fractal(p, kind, kept, 2.0, 0.5, 9, gk);
        double dropped = 0, amp = 1;
        for (int i = 0; i < octaves; i++, amp *= 0.5)
            if (i >= kept) dropped += amp;
        if (dropped > 0 && kind != ISF_FRACTAL_FBM) want += kind_mean(kind) * dropped;
        double g[3], got = isf_fractal_lod(p, F, kind, octaves, 2.0, 0.5, 9, g);
        INFO("kind " << kind << ", footprint 2^-" << k);
        REQUIRE(same_double(want, got));
        for (int j = 0; j < 3; j++) REQUIRE(same_double(gk[j], g[j])); // (a dropped octave has no gradient)
        int kc, dc;
        isf_fractal_lod_cut(F, F, octaves, 2.0, &kc, &dc);
        REQUIRE(kc == kept);
        REQUIRE(dc == octaves - kept);
    }
}

TEST_CASE("Level of detail: the rAA form encloses every sample of a region and its footprints", "[property][noise][lod][soundness]") {
    Rng rng(407);
    long total = 0, violations = 0, banded = 0;
    for (int skip = 0; skip <= 1; skip++) {
        isf_noise_set_octave_skipping(skip);
        for (int round = 0; round < 2400 * property_scale() && violations == 0; round++) {
            int kind = kKinds[round % 3], octaves = 1 + uniform_int(rng, 0, 15);
            double lac = round % 4 == 3 ? 1.93 : 2.0, gain = round % 4 == 3 ? 0.61 : 0.5;
            isf_raa cell[3];
            random_cell(rng, 30, log_uniform(rng, 1e-7, 5), cell);
            // the footprint over the same region: a form in the same shared symbols (mostly along the
            // depth, as E pixel footprints at the point's depth are), with a private part
            double fc = log_uniform(rng, 1e-6, 4), fw = fc * uniform(rng, 0, 0.9);
            isf_raa f, fin;
            isf_raa_make(&f, fc, 0.1 * fw * uniform(rng, -1, 1), 0.1 * fw * uniform(rng, -1, 1), fw * uniform(rng, -1, 1),
                         0.05 * fw);
            isf_raa in[3] = {cell[0], cell[1], cell[2]};
            inflate_for_samples(in);
            // the footprint's private part inflated as the coordinates' are (the samples' own rounding)
            double mag = std::fabs(f.c) + std::fabs(f.u) + std::fabs(f.v) + std::fabs(f.t) + f.k;
            isf_raa_make(&fin, f.c, f.u, f.v, f.t, f.k + 8 * 0x1p-53 * mag + 1e-300);
            isf_raa z;
            isf_raa_fractal_lod(&z, &in[0], &in[1], &in[2], &fin, kind, octaves, lac, gain, 5);
            double lo, hi, flo, fhi;
            isf_raa_range(&z, &lo, &hi);
            isf_raa_range(&fin, &flo, &fhi);
            int kept, dropped;
            isf_fractal_lod_cut(flo, fhi, octaves, lac, &kept, &dropped);
            banded += kept + dropped < octaves;
            total++;
            for (const auto& e : cell_samples(rng, 24)) {
                double p[3];
                sample_point(cell, e.data(), p);
                double F = f.c + f.u * e[0] + f.v * e[1] + f.t * e[2] + f.k * e[3];
                double v = isf_fractal_lod(p, F, kind, octaves, lac, gain, 5, nullptr);
                if (!(lo <= v && v <= hi)) {
                    violations++;
                    FAIL_CHECK("kind " << kind << ", " << octaves << " octaves, skipping " << skip << ": " << v
                                       << " at footprint " << F << " outside [" << lo << ", " << hi << "] (footprints ["
                                       << flo << ", " << fhi << "], kept " << kept << ", dropped " << dropped << ")");
                    break;
                }
            }
        }
    }
    isf_noise_set_octave_skipping(1);
    INFO("regions " << total << ", with a cut inside their footprints " << banded);
    CHECK(violations == 0);
    CHECK(banded > total / 10); // the bands were exercised
}

TEST_CASE("Level of detail: a narrower range of footprints keeps and drops at least as much", "[property][noise][lod]") {
    Rng rng(408);
    for (int round = 0; round < 20000; round++) {
        int octaves = 1 + uniform_int(rng, 0, 30);
        double lac = round % 3 == 0 ? uniform(rng, 1.01, 4) : 2.0;
        double lo = log_uniform(rng, 1e-9, 10), hi = lo * (1 + log_uniform(rng, 1e-6, 100));
        if (round % 10 == 0) lo = -lo;
        double a = uniform(rng, lo, hi), b = uniform(rng, lo, hi);
        double slo = std::min(a, b), shi = std::max(a, b);
        int k, d, ks, ds;
        isf_fractal_lod_cut(lo, hi, octaves, lac, &k, &d);
        isf_fractal_lod_cut(slo, shi, octaves, lac, &ks, &ds);
        INFO("[" << lo << ", " << hi << "] inside it [" << slo << ", " << shi << "], lacunarity " << lac);
        REQUIRE(ks >= k);
        REQUIRE(ds >= d);
        REQUIRE(k + d <= octaves);
        // every footprint in the range keeps the kept and drops the dropped
        double F = uniform(rng, lo, hi);
        int kf, df;
        isf_fractal_lod_cut(F, F, octaves, lac, &kf, &df);
        REQUIRE(kf + df == octaves);
        REQUIRE(kf >= k);
        REQUIRE(df >= d);
    }
}
