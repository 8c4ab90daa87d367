// The level of detail's pass (compiler/passes/lod.cpp): which fractal sums take a footprint, what the
// footprint is (s * (g . p - c), s the stretch of the noise's coordinates), and the JIT's kernels under
// a level of detail against the interpreter, bit for bit, on the host CPU and the baseline.
#include "random_graph.hpp"
#include "support.hpp"

#include "compiler/passes/passes.hpp"

#include "isf/noise.h"
#include "isf/render.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace isf;
using namespace isf::test;

namespace {

int count_op(const Graph& g, Op op) {
    int n = 0;
    for (const Node& nd : g.nodes) n += nd.op == op;
    return n;
}

// The footprints of the graph's level-of-detail sums at p, for the level of detail's params lod[4].
std::vector<double> footprints(const Graph& g, const double p[3], const double lod[4]) {
    Graph h = g;
    std::vector<double> params = g.kernel_param_array();
    for (int k = 0; k < 4; k++) params[g.params.size() + size_t(k)] = lod[k];
    std::vector<double> out;
    for (const Node& nd : g.nodes)
        if (nd.op == Op::FractalLod) h.outputs.push_back(nd.d);
    Interpreter in(h);
    for (size_t o = 1; o < h.outputs.size(); o++) out.push_back(in.point(p, params.data(), o).value);
    return out;
}


} // namespace

TEST_CASE("Level of detail: the sums with affine coordinates take a footprint", "[unit][lod]") {
    auto plain = compile_ok("surface = length(p) - 1;");
    CHECK(plain->graph.lod_params == 0);
    CHECK(plain->graph.kernel_params() == 0);

    auto one = compile_ok("surface = length(p) - 1 - 0.2 * fbm(p * 3, 12, 2, 0.5);");
    CHECK(one->graph.lod_params == 4);
    CHECK(count_op(one->graph, Op::FractalLod) == 1);
    CHECK(count_op(one->graph, Op::Fractal) == 0);

    // a warped domain has no known wavelength: the plain sum (its warp, affine, takes one)
    auto warped = compile_ok("let w = p + vec3(sin(y), 0, 0); surface = length(p) - 1 - 0.1 * fbm(w, 6, 2, 0.5) "
                             "- 0.1 * turbulence(p * 2, 4, 2, 0.5);");
    CHECK(count_op(warped->graph, Op::Fractal) == 1);
    CHECK(count_op(warped->graph, Op::FractalLod) == 1);

    // the same point everywhere: nothing to cut
    auto fixed = compile_ok("param a = 1; surface = length(p) - 1 - fbm(vec3(a, 2, 3), 4, 2, 0.5);");
    CHECK(count_op(fixed->graph, Op::FractalLod) == 0);
}

TEST_CASE("Level of detail: the footprint is the stretch times g . p - c", "[unit][lod]") {
    struct Case {
        const char* src;
        double stretch; // of the (only, or every) sum's coordinates
    } cases[] = {
        {"surface = length(p) - 1 - 0.2 * fbm(p * 3, 12, 2, 0.5);", 3},
        {"surface = length(p) - 1 - 0.2 * fbm(p / 1500, 12, 2, 0.5);", 1.0 / 1500},
        {"param k = 2.5; surface = length(p) - 1 - 0.2 * ridged(p * k + [1, 2, 3], 5, 2, 0.5);", 2.5},
        {"param k = -4; surface = length(p) - 1 - 0.2 * fbm(p * k, 5, 2, 0.5);", 4},
        // a heightfield: (2x, 0, 3z) stretches by 3 at most
        {"surface = y - 0.3 * fbm(vec3(2 * x, 0, 3 * z), 8, 2, 0.5);", 3},
        // a param in some coefficients only: the stretch is a graph expression, max(|k|, 2, 1)
        {"param k = 3; surface = length(p) - 1 - 0.1 * fbm(vec3(k * x, 2 * y, z), 6, 2, 0.5);", 3},
        // rotated and scaled: the rows have length 4
        {"surface = length(p) - 1 - 0.1 * turbulence(rotate(p, [1, 1, 0], 0.7) * 4, 6, 2, 0.5);", 4},
    };
    Rng rng(3);
    for (const Case& c : cases) {
        INFO(c.src);
        auto r = compile_ok(c.src);
        REQUIRE(count_op(r->graph, Op::FractalLod) == 1);
        for (int i = 0; i < 50; i++) {
            double p[3] = {uniform(rng, -5, 5), uniform(rng, -5, 5), uniform(rng, -5, 5)};
            double lod[4] = {uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -3, 3)};
            double depth = lod[0] * p[0] + lod[1] * p[1] + lod[2] * p[2] - lod[3];
            double F = footprints(r->graph, p, lod)[0];
            CHECK(F == Approx(c.stretch * depth).epsilon(1e-12).margin(1e-300));
            double none[4] = {0, 0, 0, 0};
            CHECK(footprints(r->graph, p, none)[0] == 0); // no level of detail: no cut
        }
    }
}

TEST_CASE("Level of detail: the JIT's kernels and the interpreter agree, both CPUs", "[unit][lod][conformance]") {
    const char* sources[] = {
        "surface = length(p) - 1 - 0.2 * fbm(p * 3, 12, 2, 0.5);",
        "param k = 3; surface = length(p) - 1 - 0.1 * fbm(vec3(k * x, 2 * y, z), 9, 2, 0.5);",
        "param f = 2; surface = length(p) - 1 - 0.1 * turbulence(p * f, 9, 1.9, 0.6, 4) - 0.1 * ridged(p * 5, 7, 2, 0.5, 2);",
        "surface = y - 0.3 * fbm(vec3(2 * x, 0, 3 * z), 16, 2, 0.5);",
    };
    Rng rng(21);
    for (const char* src : sources)
        for (Jit::Cpu cpu : both_cpus) {
            INFO(src << " " << cpu_name(cpu));
            auto r = compile_ok(src);
            const Graph& g = r->graph;
            Kernels k = kernels(g, cpu);
            Interpreter interp(g);
            std::vector<double> params = g.kernel_param_array();
            long cut = 0;
            for (int round = 0; round < 200; round++) {
                // the level of detail of a camera looking along a random direction, E pixel footprints
                double d[3] = {uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)};
                double e = round % 5 == 0 ? 0.0 : log_uniform(rng, 1e-5, 0.5);
                for (int j = 0; j < 3; j++) params[g.params.size() + size_t(j)] = e * d[j];
                params[g.params.size() + 3] = e * uniform(rng, -4, 4);
                double p[3] = {uniform(rng, -2, 2), uniform(rng, -2, 2), uniform(rng, -2, 2)};
                double out[4];
                k.point(p, params.data(), out);
                PointGrad want = interp.point(p, params.data());
                REQUIRE(same_double(out[0], want.value));
                for (int j = 0; j < 3; j++) REQUIRE(same_double(out[1 + j], want.grad[j]));
                REQUIRE(same_double(k.value(p, params.data()), want.value));
                // a batch of cells around points, each against the one-cell kernel, and that against the interpreter
                int n = 1 + round % ISF_LANES;
                isf_raa_lanes in[3], z;
                std::vector<std::array<isf_raa, 3>> cells(static_cast<size_t>(n));
                for (int i = 0; i < n; i++) {
                    random_cell(rng, 2, log_uniform(rng, 1e-6, 1), cells[size_t(i)].data());
                    for (int j = 0; j < 3; j++) isf_raa_lane_set(&in[j], i, &cells[size_t(i)][size_t(j)]);
                }
                REQUIRE(k.raa_batch);
                k.raa_batch(n, in, params.data(), &z);
                for (int i = 0; i < n; i++) {
                    isf_raa one, lane, ref = interp.raa(cells[size_t(i)].data(), params.data());
                    k.raa(cells[size_t(i)].data(), params.data(), &one);
                    isf_raa_lane_get(&z, i, &lane);
                    REQUIRE(same_raa_bits(one, lane));
                    REQUIRE(same_raa_bits(one, ref));
                }
                // the point's value lies in the range of a cell around it
                isf_raa c[3];
                random_cell(rng, 2, log_uniform(rng, 1e-6, 0.3), c);
                double pc[3] = {c[0].c, c[1].c, c[2].c};
                isf_raa rc;
                k.raa(c, params.data(), &rc);
                double lo, hi;
                isf_raa_range(&rc, &lo, &hi);
                k.point(pc, params.data(), out);
                REQUIRE(lo <= out[0]);
                REQUIRE(out[0] <= hi);
                cut += e > 1e-3;
            }
            jit(cpu).release(k.handle);
            CHECK(cut > 20);
        }
}

TEST_CASE("Level of detail: a finer cell keeps every octave its parent kept and drops every one it dropped", "[unit][lod]") {
    // the cells of a camera (isf_cell_coords), split in u, v and t as the renderer splits them; the cut
    // of each from its footprint node's rAA (what the fractal sum's rule reads)
    auto r = compile_ok("param f = 3; surface = length(p) - 1 - 0.2 * fbm(p * f, 14, 2, 0.5);");
    const Graph& g = r->graph;
    uint32_t fp = 0;
    for (const Node& nd : g.nodes)
        if (nd.op == Op::FractalLod) fp = nd.d;
    Graph h = g;
    h.outputs.push_back(fp);
    Interpreter in(h);
    isf_view view{{0, 0.3, -4}, {0, 0, 0}, {0, 1, 0}, 40, 320, 240};
    isf_camera cam;
    char err[128];
    REQUIRE(isf_camera_make(&view, &cam, err, sizeof err) == 0);
    std::vector<double> params = g.kernel_param_array();
    double pu = std::sqrt(cam.pu[0] * cam.pu[0] + cam.pu[1] * cam.pu[1] + cam.pu[2] * cam.pu[2]);
    for (int k = 0; k < 3; k++) params[g.params.size() + size_t(k)] = 0.5 * pu * cam.forward[k];
    params[g.params.size() + 3] = 0.5 * pu * (cam.forward[0] * cam.o[0] + cam.forward[1] * cam.o[1] + cam.forward[2] * cam.o[2]);
    auto cut = [&](double ua, double ub, double va, double vb, double ta, double tb, int& kept, int& dropped) {
        isf_raa xyz[3];
        isf_cell_coords(&cam, ua, ub, va, vb, ta, tb, xyz);
        isf_raa F = in.raa(xyz, params.data(), 1);
        double lo, hi;
        isf_raa_range(&F, &lo, &hi);
        isf_fractal_lod_cut(lo, hi, 14, 2.0, &kept, &dropped);
    };
    Rng rng(31);
    long pairs = 0, banded = 0;
    for (int round = 0; round < 3000; round++) {
        double ua = uniform(rng, 0, 300), ub = ua + log_uniform(rng, 1e-3, 20);
        double va = uniform(rng, 0, 220), vb = va + log_uniform(rng, 1e-3, 20);
        double ta = uniform(rng, 2.5, 5), tb = ta + log_uniform(rng, 1e-4, 2);
        int kp, dp;
        cut(ua, ub, va, vb, ta, tb, kp, dp);
        banded += kp + dp < 14;
        double um = 0.5 * (ua + ub), vm = 0.5 * (va + vb), tm = 0.5 * (ta + tb);
        double kids[6][6] = {{ua, um, va, vb, ta, tb}, {um, ub, va, vb, ta, tb}, {ua, ub, va, vm, ta, tb},
                             {ua, ub, vm, vb, ta, tb}, {ua, ub, va, vb, ta, tm}, {ua, ub, va, vb, tm, tb}};
        for (auto& c : kids) {
            int kc, dc;
            cut(c[0], c[1], c[2], c[3], c[4], c[5], kc, dc);
            INFO("parent u [" << ua << ", " << ub << "] v [" << va << ", " << vb << "] t [" << ta << ", " << tb
                              << "]: kept " << kp << ", dropped " << dp << "; child kept " << kc << ", dropped " << dc);
            REQUIRE(kc >= kp);
            REQUIRE(dc >= dp);
            pairs++;
        }
    }
    INFO("pairs " << pairs << ", parents with a cut inside them " << banded);
    CHECK(banded > 100); // (measured: 201 of 3000)
}
