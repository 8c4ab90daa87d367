// The batch forms of the rAA rules against the rules one value at a time (BENCHMARKS.md, "Batched
// rules"): ns per value for each rule with a lane form, and for the sphere's chain (three squares, two
// sums, a root, a difference), on batches of ISF_LANES ordinary values (finite, the hulls the rules make).
//   build/bench/raa_lanes [REPS]      prints a Markdown table: the median of 7 timings of each
#include "isf/raa.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace {
using Clock = std::chrono::steady_clock;
constexpr int kBatches = 256; // values: kBatches * ISF_LANES, in L1/L2 both ways

double median_ns(const std::function<void()>& f, int reps, double values) {
    std::vector<double> t;
    for (int r = 0; r < 7; r++) {
        auto t0 = Clock::now();
        for (int i = 0; i < reps; i++) f();
        t.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / (reps * values));
    }
    std::sort(t.begin(), t.end());
    return t[3];
}
} // namespace

int main(int argc, char** argv) {
    int reps = argc > 1 ? std::atoi(argv[1]) : 200;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> c(0.2, 1.5), w(0.001, 0.05);
    const int n = kBatches * ISF_LANES;
    std::vector<isf_raa> x(n), y(n), z(n), w0(n), t1(n), t2(n), t3(n);
    std::vector<isf_raa_lanes> bx(kBatches), by(kBatches), bz(kBatches), bw(kBatches), b1(kBatches), b2(kBatches),
        b3(kBatches);
    for (int i = 0; i < n; i++) {
        isf_raa_make(&x[i], c(rng), w(rng), 0, w(rng), 0.001);
        isf_raa_make(&y[i], -c(rng), 0, w(rng), w(rng), 0.001);
        isf_raa_make(&z[i], c(rng), w(rng), w(rng), 0, 0);
        isf_raa_make(&w0[i], 0.5 * w(rng) - 0.01, w(rng) + 0.02, 0, 0, 0.001);
        isf_raa_lane_set(&bw[i / ISF_LANES], i % ISF_LANES, &w0[i]);
        isf_raa_lane_set(&bx[i / ISF_LANES], i % ISF_LANES, &x[i]);
        isf_raa_lane_set(&by[i / ISF_LANES], i % ISF_LANES, &y[i]);
        isf_raa_lane_set(&bz[i / ISF_LANES], i % ISF_LANES, &z[i]);
    }
    struct Row {
        std::string name;
        std::function<void()> one, batch;
    };
    std::vector<Row> rows = {
        {"add", [&] { for (int i = 0; i < n; i++) isf_raa_add(&t1[i], &x[i], &y[i]); },
         [&] { for (int b = 0; b < kBatches; b++) isf_raa_add_n(ISF_LANES, &b1[b], &bx[b], &by[b]); }},
        {"sub", [&] { for (int i = 0; i < n; i++) isf_raa_sub(&t1[i], &x[i], &y[i]); },
         [&] { for (int b = 0; b < kBatches; b++) isf_raa_sub_n(ISF_LANES, &b1[b], &bx[b], &by[b]); }},
        {"neg", [&] { for (int i = 0; i < n; i++) isf_raa_neg(&t1[i], &x[i]); },
         [&] { for (int b = 0; b < kBatches; b++) isf_raa_neg_n(ISF_LANES, &b1[b], &bx[b]); }},
        {"scale", [&] { for (int i = 0; i < n; i++) isf_raa_scale(&t1[i], &x[i], 0.75); },
         [&] { for (int b = 0; b < kBatches; b++) isf_raa_scale_n(ISF_LANES, &b1[b], &bx[b], 0.75); }},
        {"mul", [&] { for (int i = 0; i < n; i++) isf_raa_mul(&t1[i], &x[i], &y[i]); },
         [&] { for (int b = 0; b < kBatches; b++) isf_raa_mul_n(ISF_LANES, &b1[b], &bx[b], &by[b]); }},
        {"square", [&] { for (int i = 0; i < n; i++) isf_raa_square(&t1[i], &x[i]); },
         [&] { for (int b = 0; b < kBatches; b++) isf_raa_square_n(ISF_LANES, &b1[b], &bx[b]); }},
        {"sqrt", [&] { for (int i = 0; i < n; i++) isf_raa_sqrt(&t1[i], &x[i]); },
         [&] { for (int b = 0; b < kBatches; b++) isf_raa_sqrt_n(ISF_LANES, &b1[b], &bx[b]); }},
        {"min (ranges overlap)", [&] { for (int i = 0; i < n; i++) isf_raa_min(&t1[i], &x[i], &z[i]); },
         [&] { for (int b = 0; b < kBatches; b++) isf_raa_min_n(ISF_LANES, &b1[b], &bx[b], &bz[b]); }},
        {"max (decided: y < x)", [&] { for (int i = 0; i < n; i++) isf_raa_max(&t1[i], &x[i], &y[i]); },
         [&] { for (int b = 0; b < kBatches; b++) isf_raa_max_n(ISF_LANES, &b1[b], &bx[b], &by[b]); }},
        {"abs (straddles 0)", [&] { for (int i = 0; i < n; i++) isf_raa_abs(&t1[i], &w0[i]); },
         [&] { for (int b = 0; b < kBatches; b++) isf_raa_abs_n(ISF_LANES, &b1[b], &bw[b]); }},
        {"exp (lane by lane)", [&] { for (int i = 0; i < n; i++) isf_raa_exp(&t1[i], &x[i]); },
         [&] { for (int b = 0; b < kBatches; b++) isf_raa_exp_n(ISF_LANES, &b1[b], &bx[b]); }},
        {"sphere chain (7 rules)",
         [&] {
             for (int i = 0; i < n; i++) {
                 isf_raa a, b, s;
                 isf_raa_square(&t1[i], &x[i]);
                 isf_raa_square(&t2[i], &y[i]);
                 isf_raa_square(&t3[i], &z[i]);
                 isf_raa_add(&a, &t1[i], &t2[i]);
                 isf_raa_add(&b, &a, &t3[i]);
                 isf_raa_sqrt(&s, &b);
                 isf_raa_scale(&t1[i], &s, -1.0);
             }
         },
         [&] {
             isf_raa_lanes a, b, s;
             for (int k = 0; k < kBatches; k++) {
                 isf_raa_square_n(ISF_LANES, &b1[k], &bx[k]);
                 isf_raa_square_n(ISF_LANES, &b2[k], &by[k]);
                 isf_raa_square_n(ISF_LANES, &b3[k], &bz[k]);
                 isf_raa_add_n(ISF_LANES, &a, &b1[k], &b2[k]);
                 isf_raa_add_n(ISF_LANES, &b, &a, &b3[k]);
                 isf_raa_sqrt_n(ISF_LANES, &s, &b);
                 isf_raa_scale_n(ISF_LANES, &b1[k], &s, -1.0);
             }
         }},
    };
    const char* isa_name[] = {"baseline", "AVX2"};
    int best = isf_raa_lanes_isa();
    std::printf("| rule | one at a time (ns/value) | batch, baseline (ns/value) | ratio |%s\n",
                best == ISF_LANES_AVX2 ? " batch, AVX2 (ns/value) | ratio |" : "");
    std::printf("|---|---:|---:|---:|%s\n", best == ISF_LANES_AVX2 ? "---:|---:|" : "");
    for (auto& r : rows) {
        double one = median_ns(r.one, reps, n);
        isf_raa_lanes_use(ISF_LANES_BASELINE);
        double base = median_ns(r.batch, reps, n);
        std::printf("| %s | %.2f | %.2f | %.2f |", r.name.c_str(), one, base, one / base);
        if (best == ISF_LANES_AVX2) {
            isf_raa_lanes_use(ISF_LANES_AVX2);
            double avx = median_ns(r.batch, reps, n);
            std::printf(" %.2f | %.2f |", avx, one / avx);
        }
        std::printf("\n");
    }
    (void)isa_name;
    return 0;
}
