// Tightness of the noises' rAA ranges, per noise and per cell size (relative to the feature size 1):
// the mean radius of the range the renderer uses (auto), of each form on its own (mean-value,
// lattice, Lipschitz), of plain interval arithmetic over the cell's bounding box, and a lower bound
// of the true half-range (sampled: the half spread of the noise at random points of the cell, so no
// sound range can be narrower).  Cells are axis boxes and sheared, frustum-like cells (every
// coordinate moves with u, v and t, plus a private part), centred anywhere in [-50, 50]^3.
// Also the time of one auto evaluation.  Fractal sums (fbm, 8 octaves, lacunarity 2, gain 1/2) are
// compared with every octave evaluated and with the octave-wise Lipschitz bound.
// Usage: noise_tightness [--cells N] [--no-refine] [NOISE...]   (perlin sparse worley_f1 worley_f2 worley_f2f1 fbm8)
#include "compiler/frontend.hpp"
#include "compiler/interval.hpp"
#include "isf/noise.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace {

struct Cell {
    isf_raa xyz[3];
};

using RaaFn = std::function<void(isf_raa*, const isf_raa*, const isf_raa*, const isf_raa*)>;
using PointFn = std::function<double(const double*)>;

struct Noise {
    const char* name;
    const char* source; // for the interval baseline, through the graph
    PointFn point;
    RaaFn raa[4]; // auto, mean-value, lattice, Lipschitz (empty: not a form of this noise)
};

std::vector<Cell> make_cells(int n, double r, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u01(0, 1);
    std::vector<Cell> cells(n);
    for (int c = 0; c < n; c++) {
        for (int i = 0; i < 3; i++) {
            isf_raa& a = cells[c].xyz[i];
            a = {-50 + 100 * u01(rng), 0, 0, 0, 0};
            if (c % 2 == 0) {
                (&a.u)[i] = r;
            } else {
                a.u = r * (u01(rng) - 0.5);
                a.v = r * (u01(rng) - 0.5);
                a.t = r * (u01(rng) - 0.5);
                a.k = 0.1 * r * u01(rng);
            }
            isf_raa_make(&a, a.c, a.u, a.v, a.t, a.k);
        }
    }
    return cells;
}

double cell_radius2(const Cell& c) { // the 2-norm radius of the cell's box
    double s = 0;
    for (const isf_raa& a : c.xyz) {
        double R = std::fabs(a.u) + std::fabs(a.v) + std::fabs(a.t) + a.k;
        s += R * R;
    }
    return std::sqrt(s);
}

double sampled_half_range(const PointFn& f, const Cell& c, std::mt19937_64& rng, int samples) {
    std::uniform_real_distribution<double> s(-1, 1);
    double lo = INFINITY, hi = -INFINITY;
    for (int j = 0; j < samples; j++) {
        double e[3] = {s(rng), s(rng), s(rng)}, p[3];
        for (int i = 0; i < 3; i++) {
            const isf_raa& a = c.xyz[i];
            p[i] = a.c + a.u * e[0] + a.v * e[1] + a.t * e[2] + a.k * s(rng);
        }
        double v = f(p);
        lo = std::min(lo, v), hi = std::max(hi, v);
    }
    return 0.5 * (hi - lo);
}

} // namespace

int main(int argc, char** argv) {
    int ncells = 4000;
    std::vector<std::string> only;
    for (int i = 1; i < argc; i++) {
        if (!std::strcmp(argv[i], "--cells") && i + 1 < argc) ncells = std::max(2, std::atoi(argv[++i]));
        else if (!std::strcmp(argv[i], "--no-refine")) isf_noise_set_refinement(0);
        else if (argv[i][0] != '-') only.push_back(argv[i]);
        else {
            std::fprintf(stderr, "usage: noise_tightness [--cells N] [--no-refine] [NOISE...]\n");
            return 2;
        }
    }
    const int seed = 3;
    auto worley = [&](int which) {
        Noise n{which == ISF_WORLEY_F1 ? "worley_f1" : which == ISF_WORLEY_F2 ? "worley_f2" : "worley_f2f1",
                which == ISF_WORLEY_F1   ? "surface = worley_f1(p, 3);"
                : which == ISF_WORLEY_F2 ? "surface = worley_f2(p, 3);"
                                         : "surface = worley_f2f1(p, 3);",
                [which](const double* p) { return isf_worley(p, which, seed, nullptr); },
                {}};
        for (int f = 0; f < 4; f++)
            n.raa[f] = [which, f](isf_raa* z, const isf_raa* x, const isf_raa* y, const isf_raa* w) {
                isf_raa_worley_form(z, x, y, w, which, seed, f);
            };
        return n;
    };
    std::vector<Noise> noises;
    {
        Noise n{"perlin", "surface = perlin(p, 3);", [](const double* p) { return isf_perlin(p, seed, nullptr); },
                {}};
        for (int f = 0; f < 4; f++)
            n.raa[f] = [f](isf_raa* z, const isf_raa* x, const isf_raa* y, const isf_raa* w) {
                isf_raa_perlin_form(z, x, y, w, seed, f);
            };
        noises.push_back(n);
    }
    {
        Noise n{"sparse", "surface = sparse(p, 3);", [](const double* p) { return isf_sparse(p, seed, nullptr); },
                {}};
        for (int f = 0; f < 4; f++)
            n.raa[f] = [f](isf_raa* z, const isf_raa* x, const isf_raa* y, const isf_raa* w) {
                isf_raa_sparse_form(z, x, y, w, seed, f);
            };
        noises.push_back(n);
    }
    noises.push_back(worley(ISF_WORLEY_F1));
    noises.push_back(worley(ISF_WORLEY_F2));
    noises.push_back(worley(ISF_WORLEY_F2F1));
    {
        // fbm: auto (with octave skipping), every octave (no skipping); Lipschitz computed per cell
        Noise n{"fbm8", "surface = fbm(p, 8, 2, 0.5, 3);",
                [](const double* p) { return isf_fractal(p, ISF_FRACTAL_FBM, 8, 2, 0.5, seed, nullptr); },
                {}};
        n.raa[0] = [](isf_raa* z, const isf_raa* x, const isf_raa* y, const isf_raa* w) {
            isf_raa_fractal(z, x, y, w, ISF_FRACTAL_FBM, 8, 2, 0.5, seed);
        };
        n.raa[1] = [](isf_raa* z, const isf_raa* x, const isf_raa* y, const isf_raa* w) {
            isf_raa_fractal_all(z, x, y, w, ISF_FRACTAL_FBM, 8, 2, 0.5, seed);
        };
        noises.push_back(n);
    }

    const double radii[] = {1e-6, 1e-4, 1e-3, 1e-2, 0.03, 0.1, 0.3, 1, 3, 10};
    std::printf("Mean radius of the range over %d cells per size (half axis boxes, half sheared cells).\n", ncells);
    std::printf("r: the cell's half-width (feature size 1); sampled: a lower bound of the true half-range;\n");
    std::printf("Lipschitz: the centre value +- L |r|_2 clipped to the global range; IA: interval arithmetic\n");
    std::printf("over the cell's box.  For fbm8 the mean-value column is every octave evaluated (no skipping)\n");
    std::printf("and Lipschitz is the octave-wise bound sum_i gain^i min(L lac^i |r|, B).\n\n");
    std::printf("%-11s %7s | %10s %10s %10s %10s %10s %10s | %7s %7s %7s | %7s\n", "noise", "r", "sampled", "auto",
                "mean-val", "lattice", "Lipschitz", "IA", "auto/s", "Lip/aut", "IA/aut", "ns/auto");
    for (const Noise& nz : noises) {
        if (!only.empty() && std::find(only.begin(), only.end(), nz.name) == only.end()) continue;
        auto fr = isf::compile_source("noise.isf", nz.source);
        if (!fr->ok) {
            std::fputs(fr->messages().c_str(), stderr);
            return 1;
        }
        double params[1] = {0};
        for (double r : radii) {
            std::mt19937_64 rng(11);
            std::vector<Cell> cells = make_cells(ncells, r, rng);
            double sum[6] = {0, 0, 0, 0, 0, 0}; // sampled, auto, mv, lattice, lipschitz, IA
            bool have[4];
            for (int f = 0; f < 4; f++) have[f] = bool(nz.raa[f]);
            for (const Cell& c : cells) {
                sum[0] += sampled_half_range(nz.point, c, rng, 64);
                for (int f = 0; f < 4; f++) {
                    if (!have[f]) continue;
                    isf_raa z;
                    nz.raa[f](&z, &c.xyz[0], &c.xyz[1], &c.xyz[2]);
                    sum[1 + f] += isf_raa_radius(&z);
                }
                if (!have[3]) { // the fractal sum's octave-wise Lipschitz bound
                    double R = cell_radius2(c), amp = 1, freq = 1, b = 0;
                    for (int i = 0; i < 8; i++, amp *= 0.5, freq *= 2)
                        b += amp * std::min(ISF_PERLIN_LIPSCHITZ * freq * R, ISF_PERLIN_BOUND);
                    sum[4] += b;
                }
                isf::Interval box[3];
                for (int i = 0; i < 3; i++) {
                    const isf_raa& a = c.xyz[i];
                    double R = std::fabs(a.u) + std::fabs(a.v) + std::fabs(a.t) + a.k;
                    box[i] = {a.c - R, a.c + R};
                }
                isf::Interval iv = isf::eval_interval(fr->graph, box, params);
                sum[5] += 0.5 * (iv.hi - iv.lo);
            }
            // time of the auto form alone
            auto t0 = std::chrono::steady_clock::now();
            double sink = 0;
            for (const Cell& c : cells) {
                isf_raa z;
                nz.raa[0](&z, &c.xyz[0], &c.xyz[1], &c.xyz[2]);
                sink += z.c;
            }
            double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / ncells;
            for (double& s : sum) s /= ncells;
            auto col = [&](int f) {
                static char buf[4][32];
                if (f != 4 && !have[f - 1]) return "-";
                std::snprintf(buf[f], sizeof buf[f], "%.4g", sum[f]);
                return (const char*)buf[f];
            };
            (void)sink;
            std::printf("%-11s %7g | %10.4g %10.4g %10s %10s %10s %10.4g | %7.2f %7.2f %7.2f | %7.0f\n", nz.name, r,
                        sum[0], sum[1], col(2), col(3), col(4), sum[5], sum[1] / sum[0], sum[4] / sum[1],
                        sum[5] / sum[1], ns);
        }
        std::printf("\n");
    }
    return 0;
}
