// A fractal sum's batch form by batch size (BENCHMARKS.md, "Fractal sums over a batch"): ns per call of
// isf_raa_fractal_n (fbm, lacunarity 2, gain 1/2) on batches of 1 to ISF_LANES regions, each a box of
// the given radius (lattice units of the first octave) about a random centre, the minimum of 7 timings.
// Octave skipping and the second-order form as in a render, so a region computes the octaves up to
// where its radius stops it.  With SPREAD > 0 the regions are neighbours, as a render's batch holds them:
// lane i's centre is one centre moved by SPREAD times (i % 4, i / 4) in x and y (the coarse octaves then
// share their lattice cells).
//   build/bench/fractal_lanes [OCTAVES [RADIUS [REPS [BATCH [SPREAD]]]]]   (defaults: 20, 1e-3, 2000, every
//   batch size, 0: each centre at random)
#include "isf/noise.h"
#include "isf/raa.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>

int main(int argc, char** argv) {
    int octaves = argc > 1 ? std::atoi(argv[1]) : 20;
    double radius = argc > 2 ? std::atof(argv[2]) : 1e-3;
    int reps = argc > 3 ? std::atoi(argv[3]) : 2000;
    int only = argc > 4 ? std::atoi(argv[4]) : 0;
    double spread = argc > 5 ? std::atof(argv[5]) : 0;
    if (octaves < 1 || !(radius > 0) || reps < 1 || only < 0 || only > ISF_LANES || !(spread >= 0)) {
        std::fprintf(stderr, "usage: fractal_lanes [OCTAVES [RADIUS [REPS [BATCH [SPREAD]]]]]\n");
        return 2;
    }
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> c(0.0, 4.0), f(0.1, 1.0);
    static isf_raa_lanes x, y, w, z;
    double cx = c(rng), cy = c(rng) + 4000, cz = c(rng);
    for (int i = 0; i < ISF_LANES; i++) {
        isf_raa a, b, d;
        double ax = spread > 0 ? cx + spread * (i % 4) : c(rng), by = spread > 0 ? cy + spread * (i / 4) : c(rng) + 4000,
               dz = spread > 0 ? cz : c(rng);
        isf_raa_make(&a, ax, radius * f(rng), radius * f(rng) * 0.3, radius * f(rng) * 0.1, 0);
        isf_raa_make(&b, by, radius * f(rng) * 0.2, radius * f(rng), radius * f(rng) * 0.5, 0);
        isf_raa_make(&d, dz, radius * f(rng) * 0.1, radius * f(rng) * 0.2, radius * f(rng), 0);
        isf_raa_lane_set(&x, i, &a);
        isf_raa_lane_set(&y, i, &b);
        isf_raa_lane_set(&w, i, &d);
    }
    std::printf("%d octaves, radius %g, %s, %s code\n\n| batch | ns per call | ns per lane |\n|---:|---:|---:|\n", octaves,
                radius, spread > 0 ? "neighbouring centres" : "centres at random",
                isf_raa_lanes_isa() == ISF_LANES_AVX2 ? "AVX2" : "baseline");
    for (int n = only ? only : 1; n <= (only ? only : ISF_LANES); n++) {
        double best = 1e300;
        int calls = std::max(1, reps * 4 / (n + 3));
        for (int t = 0; t < 7; t++) {
            auto t0 = std::chrono::steady_clock::now();
            for (int k = 0; k < calls; k++) isf_raa_fractal_n(n, &z, &x, &y, &w, ISF_FRACTAL_FBM, octaves, 2, 0.5, 42);
            double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / calls;
            best = std::min(best, ns);
        }
        std::printf("| %d | %.0f | %.0f |\n", n, best, best / n);
    }
    return 0;
}
