// The noises: soundness of every rAA form at cell radii from 1e-9 to 1e3 of the feature size (also
// straddling lattice boundaries and at planet-sized coordinates), gradients against finite
// differences, and their known properties.
#include "random_graph.hpp"
#include "support.hpp"

#include "isf/noise.h"
#include "isf/raa.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>

using namespace isf::test;

namespace {


using PointFn = std::function<double(const double p[3], double g[3])>;
using RaaFn = std::function<void(isf_raa* z, const isf_raa in[3])>;

struct Noise {
    std::string name;
    PointFn point;
    std::vector<std::pair<std::string, RaaFn>> forms;
};

// octaves: of the fractal sums (the finite-difference test uses fewer: its steps must resolve the
// finest octave)
std::vector<Noise> noises(int octaves = 12) {
    std::vector<Noise> out;
    const int seed = 7;
    auto forms3 = [](auto fn) {
        std::vector<std::pair<std::string, RaaFn>> f;
        for (auto [name, form] : {std::pair{"auto", ISF_NOISE_AUTO}, std::pair{"mean-value", ISF_NOISE_MEAN_VALUE},
                                  std::pair{"lattice", ISF_NOISE_LATTICE}, std::pair{"lipschitz", ISF_NOISE_LIPSCHITZ}})
            f.push_back({name, [fn, form = form](isf_raa* z, const isf_raa in[3]) { fn(z, in, form); }});
        return f;
    };
    out.push_back({"perlin", [](const double p[3], double g[3]) { return isf_perlin(p, seed, g); },
                   forms3([](isf_raa* z, const isf_raa in[3], int form) { isf_raa_perlin_form(z, &in[0], &in[1], &in[2], seed, form); })});
    out.push_back({"sparse", [](const double p[3], double g[3]) { return isf_sparse(p, seed, g); },
                   forms3([](isf_raa* z, const isf_raa in[3], int form) { isf_raa_sparse_form(z, &in[0], &in[1], &in[2], seed, form); })});
    for (int which : {ISF_WORLEY_F1, ISF_WORLEY_F2, ISF_WORLEY_F2F1}) {
        std::string name = which == ISF_WORLEY_F1 ? "worley F1" : which == ISF_WORLEY_F2 ? "worley F2" : "worley F2-F1";
        out.push_back({name, [which](const double p[3], double g[3]) { return isf_worley(p, which, seed, g); },
                       forms3([which](isf_raa* z, const isf_raa in[3], int form) {
                           isf_raa_worley_form(z, &in[0], &in[1], &in[2], which, seed, form);
                       })});
    }
    for (int kind : {ISF_FRACTAL_FBM, ISF_FRACTAL_TURBULENCE, ISF_FRACTAL_RIDGED})
        for (auto [lac, gain] : {std::pair{2.0, 0.5}, std::pair{1.93, 0.6}}) {
            std::string name = std::string(kind == ISF_FRACTAL_FBM ? "fbm" : kind == ISF_FRACTAL_TURBULENCE ? "turbulence" : "ridged") +
                               " (" + std::to_string(octaves) + " octaves, lacunarity " + std::to_string(lac) + ", gain " +
                               std::to_string(gain) + ")";
            out.push_back({name, [=](const double p[3], double g[3]) { return isf_fractal(p, kind, octaves, lac, gain, seed, g); },
                           {{"skipping", [=](isf_raa* z, const isf_raa in[3]) {
                                 isf_raa_fractal(z, &in[0], &in[1], &in[2], kind, octaves, lac, gain, seed);
                             }},
                            {"every octave", [=](isf_raa* z, const isf_raa in[3]) {
                                 isf_raa_fractal_all(z, &in[0], &in[1], &in[2], kind, octaves, lac, gain, seed);
                             }}}});
        }
    return out;
}

// A random cell: radius log-uniform in [1e-9, 1e3] (the feature size is 1), centred on ordinary
// coordinates, or just off a lattice boundary, or at planet size; boxes and sheared cells.
void random_noise_cell(Rng& rng, isf_raa xyz[3]) {
    double r = log_uniform(rng, 1e-9, 1e3);
    random_cell(rng, 1.0, r, xyz);
    int where = uniform_int(rng, 0, 4);
    for (int k = 0; k < 3; k++) {
        if (where == 0) xyz[k].c = uniform(rng, -20, 20);
        if (where == 1) xyz[k].c = std::round(uniform(rng, -20, 20)) + uniform(rng, -2, 2) * r; // straddles
        if (where == 2) xyz[k].c = uniform(rng, 6.3e6, 6.4e6);                                  // a planet
        if (where == 3) xyz[k].c = uniform(rng, -1e3, 1e3);
        if (where == 4) xyz[k].c = (uniform_int(rng, 0, 1) ? 1 : -1) * log_uniform(rng, 1e15, 1e300); // beyond the lattice
        isf_raa_make(&xyz[k], xyz[k].c, xyz[k].u, xyz[k].v, xyz[k].t, xyz[k].k);
    }
}

} // namespace

TEST_CASE("Every rAA form of every noise encloses every sample", "[property][noise][soundness]") {
    Rng rng(9001);
    long total = 0, violations = 0, top = 0;
    for (const Noise& n : noises()) {
        bool fractal = n.forms.size() == 2;
        for (const auto& [form, raa] : n.forms) {
            int cells = (fractal ? 1500 : 4400) * property_scale();
            for (int ci = 0; ci < cells && violations == 0; ci++) {
                isf_raa cell[3];
                random_noise_cell(rng, cell);
                isf_raa in[3] = {cell[0], cell[1], cell[2]};
                inflate_for_samples(in);
                isf_raa z;
                raa(&z, in);
                double lo, hi;
                isf_raa_range(&z, &lo, &hi);
                total++;
                if (isf_raa_is_top(&z)) top++;
                for (const auto& e : cell_samples(rng, 16)) {
                    double p[3];
                    sample_point(cell, e.data(), p);
                    double v = n.point(p, nullptr);
                    if (std::isnan(v)) continue;
                    // the value in the range, and in the affine form itself at the same shared symbols
                    bool in_range = lo <= v && v <= hi;
                    double at = z.c + z.u * e[0] + z.v * e[1] + z.t * e[2];
                    bool in_form = isf_raa_is_top(&z) || std::fabs(v - at) <= z.k * (1 + 1e-12) + 1e-300;
                    if (!in_range || !in_form) {
                        violations++;
                        FAIL_CHECK(n.name << " (" << form << "): " << v << " at (" << p[0] << ", " << p[1] << ", " << p[2]
                                          << ") outside " << (in_range ? "the affine form " : "the range ") << "[" << lo
                                          << ", " << hi << "]\n x " << show_raa(cell[0]) << "\n y " << show_raa(cell[1]) << "\n z "
                                          << show_raa(cell[2]) << "\n result " << show_raa(z));
                        break;
                    }
                }
            }
        }
    }
    INFO("cells " << total << ", top " << top);
    CHECK(violations == 0);
    CHECK(total >= 100000);
    CHECK(top == 0); // every noise is bounded: no form ever needs the whole line for finite cells
}

TEST_CASE("Noise gradients match finite differences", "[property][noise][gradient]") {
    Rng rng(17);
    for (const Noise& n : noises(5)) {
        long checked = 0, skipped = 0;
        for (int i = 0; i < 2000; i++) {
            double p[3] = {uniform(rng, -10, 10), uniform(rng, -10, 10), uniform(rng, -10, 10)};
            double g[3];
            n.point(p, g);
            for (int k = 0; k < 3; k++) {
                double fd[2];
                for (int s = 0; s < 2; s++) {
                    double h = s ? 1e-6 : 1e-5;
                    double a[3] = {p[0], p[1], p[2]}, b[3] = {p[0], p[1], p[2]};
                    a[k] += h, b[k] -= h;
                    fd[s] = (n.point(a, nullptr) - n.point(b, nullptr)) / (a[k] - b[k]);
                }
                double mag = std::max(1.0, std::fabs(fd[1]));
                if (std::fabs(fd[0] - fd[1]) > 1e-4 * mag) {
                    skipped++; // a crease (worley, turbulence, ridged): finite differences prove nothing
                    continue;
                }
                checked++;
                INFO(n.name << " d/d" << "xyz"[k] << " at (" << p[0] << ", " << p[1] << ", " << p[2] << ")");
                CHECK(std::fabs(g[k] - fd[1]) <= 1e-4 * mag);
            }
        }
        INFO(n.name << ": checked " << checked << ", skipped " << skipped);
        CHECK(checked > 20 * skipped);
    }
}

TEST_CASE("Perlin's Hessian matches finite differences of its gradient, beside isf_perlin's value and gradient",
          "[property][noise][gradient]") {
    Rng rng(23);
    long checked = 0;
    for (int i = 0; i < 4000; i++) {
        // ordinary points, points next to lattice planes, far-out points
        double p[3];
        for (int k = 0; k < 3; k++) {
            p[k] = uniform(rng, -30, 30);
            if (i % 3 == 1) // (further than the step of the differences, which would cross it)
                p[k] = std::round(p[k]) + (uniform_int(rng, 0, 1) ? 1 : -1) * uniform(rng, 2e-5, 1e-3);
            if (i % 3 == 2) p[k] += 1e6;
        }
        const int seed = i % 11;
        double g[3], h[6], g0[3];
        double v = isf_perlin_hessian(p, seed, g, h);
        double v0 = isf_perlin(p, seed, g0);
        REQUIRE(v == v0);
        REQUIRE((g[0] == g0[0] && g[1] == g0[1] && g[2] == g0[2]));
        // the value alone (perlin_point_value: its own arithmetic) is the same double, its sign of zero too
        double vn = isf_perlin(p, seed, nullptr);
        REQUIRE(std::memcmp(&vn, &v, sizeof v) == 0);
        // H_jk = d g_j / d x_k (central differences of the analytic gradient: error about step^2 times
        // the third derivatives' bound)
        const int pair[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
        for (int e = 0; e < 6; e++) {
            int j = pair[e][0], k = pair[e][1];
            double step = 1e-5, a[3] = {p[0], p[1], p[2]}, b[3] = {p[0], p[1], p[2]}, ga[3], gb[3];
            a[k] += step, b[k] -= step;
            isf_perlin(a, seed, ga);
            isf_perlin(b, seed, gb);
            double fd = (ga[j] - gb[j]) / (a[k] - b[k]);
            INFO("H" << "xyz"[j] << "xyz"[k] << " at (" << p[0] << ", " << p[1] << ", " << p[2] << ") seed " << seed);
            CHECK(std::fabs(h[e] - fd) <= 1e-6 * std::max(1.0, std::fabs(fd)) + 1e-4 * (std::fabs(p[k]) > 1e5));
            // (far out, p +- step is rounded to 2^-33: the differences are that much coarser)
            checked++;
        }
        CHECK(std::fabs(h[0]) <= 12.6);
        CHECK(std::fabs(h[3]) <= 10.9);
    }
    CHECK(checked == 24000);
    // on lattice planes and at signed zeros, where the corners' offsets are 0 or -1 exactly
    for (int i = 0; i < 2000; i++) {
        double p[3];
        for (int k = 0; k < 3; k++) {
            int m = uniform_int(rng, 0, 3);
            p[k] = m == 0 ? (uniform_int(rng, 0, 1) ? 0.0 : -0.0) : m == 1 ? std::round(uniform(rng, -40, 40)) : uniform(rng, -40, 40);
        }
        double g[3], h[6];
        double v = isf_perlin_hessian(p, i % 7, g, h), vn = isf_perlin(p, i % 7, nullptr);
        REQUIRE(std::memcmp(&vn, &v, sizeof v) == 0);
    }
}

TEST_CASE("The second-order forms of Perlin and sparse noise: sound near the feature size, never wider, and narrower there",
          "[property][noise][soundness]") {
    // cells of radius 1e-3 to 1 (the second-order forms' range and around it), sheared, with private
    // parts, at ordinary coordinates, straddling lattice planes and at planet size; the plain forms (the
    // refinement off) beside them on the same cell
    struct Case {
        const char* name;
        std::function<double(const double*)> point;
        std::function<void(isf_raa*, const isf_raa*)> raa;
        double ratio[3]; // the most the mean radius may be of the plain form's, per band of r
    };
    const int seed = 5;
    const Case cases[] = {
        {"perlin", [](const double* p) { return isf_perlin(p, seed, nullptr); },
         [](isf_raa* z, const isf_raa* in) { isf_raa_perlin(z, &in[0], &in[1], &in[2], seed); }, {0.9, 0.75, 0.75}},
        {"sparse", [](const double* p) { return isf_sparse(p, seed, nullptr); },
         [](isf_raa* z, const isf_raa* in) { isf_raa_sparse(z, &in[0], &in[1], &in[2], seed); }, {0.9, 0.75, 0.75}},
    };
    for (const Case& cs : cases) {
        Rng rng(4242);
        long violations = 0, wider = 0;
        double sum_so[3] = {0, 0, 0}, sum_plain[3] = {0, 0, 0};
        int count[3] = {0, 0, 0};
        int cells = (cs.name[0] == 'p' ? 6000 : 2500) * property_scale();
        for (int ci = 0; ci < cells && violations == 0 && wider == 0; ci++) {
            double r = log_uniform(rng, 1e-3, 1.0);
            isf_raa cell[3];
            random_cell(rng, 1.0, r, cell);
            int where = ci % 3;
            for (int k = 0; k < 3; k++) {
                if (where == 0) cell[k].c = uniform(rng, -20, 20);
                if (where == 1) cell[k].c = std::round(uniform(rng, -20, 20)) + uniform(rng, -1, 1) * r;
                if (where == 2) cell[k].c = uniform(rng, 6.3e6, 6.4e6);
                isf_raa_make(&cell[k], cell[k].c, cell[k].u, cell[k].v, cell[k].t, cell[k].k);
            }
            isf_raa in[3] = {cell[0], cell[1], cell[2]};
            inflate_for_samples(in);
            isf_raa z, plain;
            cs.raa(&z, in);
            isf_noise_set_refinement(0);
            cs.raa(&plain, in);
            isf_noise_set_refinement(1);
            double lo, hi;
            isf_raa_range(&z, &lo, &hi);
            double rz = isf_raa_radius(&z), rp = isf_raa_radius(&plain);
            if (!(rz <= rp * (1 + 1e-12) + 1e-300)) {
                wider++;
                FAIL_CHECK(cs.name << ": wider than the plain form: " << rz << " > " << rp << "\n x " << show_raa(cell[0])
                                   << "\n y " << show_raa(cell[1]) << "\n z " << show_raa(cell[2]));
            }
            int band = r < 0.01 ? 0 : r < 0.05 ? 1 : r < 0.15 ? 2 : -1;
            if (band >= 0) sum_so[band] += rz, sum_plain[band] += rp, count[band]++;
            for (const auto& e : cell_samples(rng, 24)) {
                double p[3];
                sample_point(cell, e.data(), p);
                double v = cs.point(p);
                bool in_range = lo <= v && v <= hi;
                double at = z.c + z.u * e[0] + z.v * e[1] + z.t * e[2];
                bool in_form = std::fabs(v - at) <= z.k * (1 + 1e-12) + 1e-300;
                if (!in_range || !in_form) {
                    violations++;
                    FAIL_CHECK(cs.name << ": " << v << " at (" << p[0] << ", " << p[1] << ", " << p[2] << ") outside "
                                       << (in_range ? "the affine form " : "the range ") << "[" << lo << ", " << hi
                                       << "]\n x " << show_raa(cell[0]) << "\n y " << show_raa(cell[1]) << "\n z "
                                       << show_raa(cell[2]) << "\n result " << show_raa(z));
                    break;
                }
            }
        }
        CHECK(violations == 0);
        CHECK(wider == 0);
        // the mean radius against the plain form's (bench/noise_tightness, on its cells: Perlin 0.78 at r =
        // 0.01, 0.6 at 0.03, 0.61 at 0.1; sparse 0.83, 0.65, 0.62)
        for (int b = 0; b < 3; b++) {
            INFO(cs.name << ", band " << b << ": " << count[b] << " cells, second order " << sum_so[b] / count[b]
                         << ", plain " << sum_plain[b] / count[b]);
            REQUIRE(count[b] > 50);
            CHECK(sum_so[b] < cs.ratio[b] * sum_plain[b]);
        }
    }
}

TEST_CASE("Sparse noise: the sum over every impulse of the 3x3x3 cells about p, bit for bit", "[property][noise]") {
    // isf/noise.h's definition, term by term in the order of the cells and impulses (the runtime skips the
    // cells too far from p to hold an impulse within the kernel's radius: it must skip no other)
    Rng rng(31);
    long terms = 0;
    for (int it = 0; it < 20000; it++) {
        double p[3];
        for (double& x : p) x = uniform(rng, -60, 60);
        if (it % 2 == 0) // just off a lattice plane: gaps of nearly 0 and 1
            for (double& x : p)
                if (uniform_int(rng, 0, 1)) x = std::floor(x) + (uniform_int(rng, 0, 1) ? 1e-13 : 1 - 1e-13);
        int seed = uniform_int(rng, 0, 9);
        double fl[3] = {std::floor(p[0]), std::floor(p[1]), std::floor(p[2])}, t[3];
        for (int k = 0; k < 3; k++) t[k] = p[k] - fl[k];
        double n = 0, g[3] = {0, 0, 0};
        for (int di = -1; di <= 1; di++)
            for (int dj = -1; dj <= 1; dj++)
                for (int dk = -1; dk <= 1; dk++) {
                    double q[ISF_SPARSE_IMPULSES][3], w[ISF_SPARSE_IMPULSES];
                    isf_sparse_impulses(int64_t(fl[0]) + di, int64_t(fl[1]) + dj, int64_t(fl[2]) + dk, seed, q, w);
                    const int off[3] = {di, dj, dk};
                    for (int m = 0; m < ISF_SPARSE_IMPULSES; m++) {
                        double d[3];
                        for (int c = 0; c < 3; c++) d[c] = t[c] - (off[c] + q[m][c]);
                        double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                        if (!(d2 < 1)) continue;
                        double sk = 1 - d2;
                        n += w[m] * (sk * sk * sk);
                        double f = -6 * w[m] * (sk * sk);
                        for (int c = 0; c < 3; c++) g[c] += f * d[c];
                        terms++;
                    }
                }
        double gr[3];
        double v = isf_sparse(p, seed, gr);
        INFO("p " << p[0] << " " << p[1] << " " << p[2]);
        CHECK(v == ISF_SPARSE_SCALE * n);
        for (int c = 0; c < 3; c++) CHECK(gr[c] == ISF_SPARSE_SCALE * g[c]);
    }
    CHECK(terms > 100000);
}

TEST_CASE("Sparse noise's kernel: its third directional derivatives within ISF_SPARSE_KERNEL_THIRD",
          "[property][noise][bounds]") {
    // k(x) = (1 - |x|^2)^3 inside the unit ball: the third derivative of k(x + s d) in s, by central
    // differences of its exact second derivative d^T H(x + s d) d (H = -6 (1 - |x|^2)^2 I + 24 (1 - |x|^2) x x^T)
    auto second = [](const double x[3], const double d[3]) {
        double s = 1 - (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        if (!(s > 0)) return 0.0;
        double xd = x[0] * d[0] + x[1] * d[1] + x[2] * d[2], dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        return -6 * s * s * dd + 24 * s * xd * xd;
    };
    Rng rng(77);
    double most = 0;
    for (int i = 0; i < 200000; i++) {
        double x[3], d[3], n = 0;
        for (int k = 0; k < 3; k++) x[k] = uniform(rng, -1, 1), d[k] = uniform(rng, -1, 1), n += d[k] * d[k];
        if (i % 4 == 0) { // near the sphere |x| = 1, where the bound is attained
            double m = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) / uniform(rng, 0.99, 1.0);
            for (double& c : x) c /= m;
        }
        n = std::sqrt(n);
        for (double& c : d) c /= n;
        const double h = 1e-5;
        double a[3], b[3];
        for (int k = 0; k < 3; k++) a[k] = x[k] + h * d[k], b[k] = x[k] - h * d[k];
        double sa = 1 - (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), sb = 1 - (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        if (!(sa > 0 && sb > 0)) continue; // (a difference across the sphere: the kernel is only C2 there)
        double third = (second(a, d) - second(b, d)) / (2 * h);
        most = std::max(most, std::fabs(third));
    }
    INFO("the largest third derivative found " << most);
    CHECK(most <= ISF_SPARSE_KERNEL_THIRD * (1 + 1e-6));
    CHECK(most >= 0.95 * ISF_SPARSE_KERNEL_THIRD);
}

TEST_CASE("Gradient noise is zero on every lattice point and within its proven bounds", "[property][noise]") {
    Rng rng(3);
    for (int i = 0; i < 2000; i++) {
        double p[3] = {std::floor(uniform(rng, -1e6, 1e6)), std::floor(uniform(rng, -50, 50)), std::floor(uniform(rng, -50, 50))};
        int seed = uniform_int(rng, -1000, 1000);
        CHECK(isf_perlin(p, seed, nullptr) == 0.0);
    }
    double biggest = 0, steepest = 0;
    for (int i = 0; i < 200000; i++) {
        double p[3] = {uniform(rng, -50, 50), uniform(rng, -50, 50), uniform(rng, -50, 50)};
        double g[3];
        double v = isf_perlin(p, i % 17, g);
        biggest = std::max(biggest, std::fabs(v));
        steepest = std::max(steepest, std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]));
        // the Lipschitz bound, between nearby points
        double q[3] = {p[0] + uniform(rng, -0.1, 0.1), p[1] + uniform(rng, -0.1, 0.1), p[2] + uniform(rng, -0.1, 0.1)};
        double d = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
        CHECK(std::fabs(isf_perlin(q, i % 17, nullptr) - v) <= ISF_PERLIN_LIPSCHITZ * d + 1e-12);
    }
    CHECK(biggest <= ISF_PERLIN_BOUND);
    CHECK(biggest > 0.8);   // and it does reach most of that range
    CHECK(steepest <= ISF_PERLIN_LIPSCHITZ);
}

TEST_CASE("Cellular noise: 0 <= F1 <= F2, both exact and 1-Lipschitz", "[property][noise]") {
    Rng rng(5);
    for (int i = 0; i < 20000; i++) {
        double p[3] = {uniform(rng, -100, 100), uniform(rng, -100, 100), uniform(rng, -100, 100)};
        int seed = uniform_int(rng, 0, 50);
        double f1 = isf_worley(p, ISF_WORLEY_F1, seed, nullptr), f2 = isf_worley(p, ISF_WORLEY_F2, seed, nullptr);
        double d = isf_worley(p, ISF_WORLEY_F2F1, seed, nullptr);
        CHECK(0 <= f1);
        CHECK(f1 <= f2);
        CHECK(f2 <= ISF_WORLEY_F2_BOUND);
        CHECK(f1 <= ISF_WORLEY_F1_BOUND);
        CHECK(d == f2 - f1);
        if (i % 4 == 0) {
            // against brute force over the 9x9x9 cells around p (the search skips cells that cannot
            // hold a nearer point: it must find the same two, and their gradients); every other point
            // lies just off a lattice plane, where the cells' gaps are nearly 0 or 1
            if (i % 8 == 0)
                for (double& x : p) x = std::floor(x) + (uniform_int(rng, 0, 1) ? 1e-12 : 1 - 1e-12);
            f1 = isf_worley(p, ISF_WORLEY_F1, seed, nullptr), f2 = isf_worley(p, ISF_WORLEY_F2, seed, nullptr);
            double b1 = INFINITY, b2 = INFINITY, v1[3] = {0, 0, 0}, v2[3] = {0, 0, 0};
            for (int a = -4; a <= 4; a++)
                for (int b = -4; b <= 4; b++)
                    for (int c = -4; c <= 4; c++) {
                        double q[3];
                        double f[3] = {std::floor(p[0]), std::floor(p[1]), std::floor(p[2])};
                        isf_worley_point(int64_t(f[0]) + a, int64_t(f[1]) + b, int64_t(f[2]) + c, seed, q);
                        double e[3] = {p[0] - (f[0] + a + q[0]), p[1] - (f[1] + b + q[1]), p[2] - (f[2] + c + q[2])};
                        double dd = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
                        if (dd < b1) {
                            b2 = b1, b1 = dd;
                            std::copy(v1, v1 + 3, v2), std::copy(e, e + 3, v1);
                        } else if (dd < b2) {
                            b2 = dd;
                            std::copy(e, e + 3, v2);
                        }
                    }
            CHECK(f1 == Approx(b1).epsilon(1e-12));
            CHECK(f2 == Approx(b2).epsilon(1e-12));
            double g1[3], g2[3];
            isf_worley(p, ISF_WORLEY_F1, seed, g1);
            isf_worley(p, ISF_WORLEY_F2, seed, g2);
            for (int k = 0; k < 3; k++) {
                CHECK(g1[k] == Approx(v1[k] / b1).margin(1e-9));
                CHECK(g2[k] == Approx(v2[k] / b2).margin(1e-9));
            }
        }
        double q[3] = {p[0] + uniform(rng, -0.5, 0.5), p[1] + uniform(rng, -0.5, 0.5), p[2] + uniform(rng, -0.5, 0.5)};
        double dist = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
        CHECK(std::fabs(isf_worley(q, ISF_WORLEY_F1, seed, nullptr) - f1) <= dist * (1 + 1e-12));
        CHECK(std::fabs(isf_worley(q, ISF_WORLEY_F2, seed, nullptr) - f2) <= dist * (1 + 1e-12));
    }
}

// The fractal sums' point function as isf/noise.h defines it: octave i at p * lacunarity^i (repeated
// products) with seed + i, one isf_perlin at a time, summed in order; octaves dropped by the cut F add
// their term's mean.  (The runtime evaluates the octaves side by side, ISF_LANES at a time.)
double fractal_by_octaves(const double p[3], double F, int kind, int octaves, double lac, double gain, int seed, double grad[3]) {
    double sum = 0, g[3] = {0, 0, 0}, dropped = 0, amp = 1, freq = 1;
    for (int i = 0; i < octaves; i++) {
        if (freq * F > 1) {
            dropped += amp;
        } else {
            double q[3] = {p[0] * freq, p[1] * freq, p[2] * freq}, gi[3];
            double n = isf_perlin(q, seed + i, gi), term = n, dterm = 1;
            if (kind == ISF_FRACTAL_TURBULENCE) term = std::fabs(n), dterm = n < 0 ? -1 : 1;
            if (kind == ISF_FRACTAL_RIDGED) {
                double r = 1 - std::fabs(n);
                term = r * r, dterm = -2 * r * (n < 0 ? -1 : 1);
            }
            sum += amp * term;
            for (int k = 0; k < 3; k++) g[k] += (amp * freq * dterm) * gi[k];
        }
        amp *= gain;
        freq *= lac;
    }
    for (int k = 0; k < 3; k++) grad[k] = g[k];
    if (dropped > 0 && kind != ISF_FRACTAL_FBM)
        sum += (kind == ISF_FRACTAL_TURBULENCE ? ISF_PERLIN_MEAN_ABS : ISF_PERLIN_MEAN_RIDGED) * dropped;
    return sum;
}

TEST_CASE("Fractal sums' point function: isf_perlin octave by octave, bit for bit, on both instruction sets",
          "[property][noise][lanes]") {
    for (int isa : {ISF_LANES_BASELINE, ISF_LANES_AVX2}) {
        if (isf_raa_lanes_use(isa) != isa) {
            WARN("this CPU has no AVX2: only the baseline code is tested here");
            continue;
        }
        Rng rng(77 + isa);
        long checked = 0, far = 0;
        for (int it = 0; it < 6000; it++) {
            int kind = uniform_int(rng, 0, 2) == 0 ? ISF_FRACTAL_FBM : uniform_int(rng, 0, 1) ? ISF_FRACTAL_TURBULENCE : ISF_FRACTAL_RIDGED;
            int octaves = uniform_int(rng, 1, 40); // (batches of 16 with ragged tails)
            double lac = uniform(rng, 1.5, 3.1), gain = uniform(rng, 0.3, 0.7);
            int seed = uniform_int(rng, -5, 100);
            double scale = it % 4 == 0 ? 1e9 : it % 4 == 1 ? 1e3 : 20; // (1e9: cells beyond 2^31 in the later octaves)
            double p[3] = {uniform(rng, -scale, scale), uniform(rng, -scale, scale), uniform(rng, -scale, scale)};
            double F = it % 3 == 0 ? 0.0 : log_uniform(rng, 1e-6, 1.0); // (a cut: some octaves dropped)
            double g[3], want_g[3];
            double v = F == 0 ? isf_fractal(p, kind, octaves, lac, gain, seed, g) : isf_fractal_lod(p, F, kind, octaves, lac, gain, seed, g);
            double want = fractal_by_octaves(p, F, kind, octaves, lac, gain, seed, want_g);
            INFO("kind " << kind << ", " << octaves << " octaves, lacunarity " << lac << ", F " << F << ", p " << p[0] << " " << p[1] << " " << p[2]);
            CHECK(std::memcmp(&v, &want, sizeof v) == 0);
            CHECK(std::memcmp(g, want_g, sizeof g) == 0);
            double none = F == 0 ? isf_fractal(p, kind, octaves, lac, gain, seed, nullptr)
                                 : isf_fractal_lod(p, F, kind, octaves, lac, gain, seed, nullptr);
            CHECK(std::memcmp(&none, &want, sizeof none) == 0); // (the value without the gradient: the same)
            checked++;
            far += scale == 1e9;
        }
        CHECK(checked == 6000);
        CHECK(far > 1000);
    }
    isf_raa_lanes_use(ISF_LANES_AVX2); // (back to the CPU's best)
}

TEST_CASE("Noises are deterministic and depend on the seed", "[property][noise]") {
    // the same field on every machine: fixed tables and integer hashes (these values were computed
    // once; a change of any of them changes every rendered image)
    double p[3] = {0.3, 1.7, -2.2};
    double a = isf_perlin(p, 0, nullptr), b = isf_perlin(p, 0, nullptr), c = isf_perlin(p, 1, nullptr);
    CHECK(a == b);
    CHECK(a != c);
    CHECK(isf_sparse(p, 0, nullptr) != isf_sparse(p, 1, nullptr));
    CHECK(isf_worley(p, ISF_WORLEY_F1, 0, nullptr) != isf_worley(p, ISF_WORLEY_F1, 1, nullptr));
    CHECK(isf_noise_hash(1, 2, 3, 4) == isf_noise_hash(1, 2, 3, 4));
    CHECK(isf_noise_hash(1, 2, 3, 4) != isf_noise_hash(1, 2, 3, 5));
    // sparse noise: its impulses stay in their cells (offsets in [0, 1)), weights in [-1, 1]
    double q[ISF_SPARSE_IMPULSES][3], w[ISF_SPARSE_IMPULSES];
    isf_sparse_impulses(-3, 4, 5, 9, q, w);
    for (int m = 0; m < ISF_SPARSE_IMPULSES; m++) {
        for (int k = 0; k < 3; k++) CHECK((q[m][k] >= 0 && q[m][k] < 1));
        CHECK(std::fabs(w[m]) <= 1);
    }
}

TEST_CASE("Fractal sums: skipping octaves stays sound and saves evaluations", "[property][noise]") {
    Rng rng(11);
    isf_noise_counters_reset();
    long wider = 0;
    for (int i = 0; i < 3000; i++) {
        isf_raa cell[3];
        random_cell(rng, 1.0, log_uniform(rng, 1e-4, 10), cell);
        for (int k = 0; k < 3; k++) {
            cell[k].c = uniform(rng, -50, 50);
            isf_raa_make(&cell[k], cell[k].c, cell[k].u, cell[k].v, cell[k].t, cell[k].k);
        }
        isf_raa skip, all;
        isf_raa_fractal(&skip, &cell[0], &cell[1], &cell[2], ISF_FRACTAL_FBM, 16, 2.0, 0.5, 3);
        isf_raa_fractal_all(&all, &cell[0], &cell[1], &cell[2], ISF_FRACTAL_FBM, 16, 2.0, 0.5, 3);
        // the bound of a skipped octave is what its own evaluation would give at most, or close
        if (isf_raa_radius(&skip) > 1.5 * isf_raa_radius(&all) + 1e-12) wider++;
    }
    uint64_t evaluated, skipped;
    isf_noise_counters(&evaluated, &skipped);
    INFO("octaves evaluated " << evaluated << ", skipped " << skipped << ", cells with ranges 1.5x wider " << wider);
    CHECK(skipped > 0);
    CHECK(evaluated > 0);
    CHECK(wider <= 300); // skipping rarely costs tightness
}
