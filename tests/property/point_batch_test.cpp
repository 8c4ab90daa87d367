// The batched point and value kernels (isf/kernel.h: isf_point_batch_fn, isf_value_batch_fn and their
// specialised forms) against the kernels of one point: lane by lane the same doubles, bit for bit (NaN
// as NaN), on random graphs (every op, select and the comparisons included), on the examples (the
// noises, fractal sums and the level of detail's footprint, called lane by lane), on both instruction
// sets and both forms of the specialised kernels, with lanes of unrelated points (far apart, huge,
// NaN) side by side.  ISF_PROPERTY_SCALE=N runs N times as many graphs.
#include "random_graph.hpp"
#include "support.hpp"

#include "compiler/prune.hpp"
#include "isf/spec.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>

using namespace isf;
using namespace isf::test;

namespace {

constexpr int L = ISF_POINT_LANES;

// Lanes of points: mostly inside a random cell (as a band leaf's pixels), some anywhere, some extreme.
void random_lanes(Rng& rng, const isf_raa cell[3], double pts[L][3]) {
    for (int l = 0; l < L; l++) {
        int kind = uniform_int(rng, 0, 9);
        if (kind < 7) {
            double e[6];
            for (double& x : e) x = uniform(rng, -1, 1);
            sample_point(cell, e, pts[l]);
        } else if (kind < 9) {
            for (double& x : pts[l]) x = uniform(rng, -50, 50);
        } else {
            static const double odd[] = {0.0, -0.0, 1e300, -1e300, 1e-300, NAN, INFINITY};
            for (double& x : pts[l]) x = odd[uniform_int(rng, 0, 6)];
        }
    }
}

// Each lane of the batched kernels (under sp, when not null) against the one-point kernels.
void check_lanes(const Kernels& k, const std::vector<double>& params, const double pts[L][3], const isf_spec* sp,
                 long* checked) {
    double soa[3 * L], vb[L], pb[4 * L];
    for (int l = 0; l < L; l++)
        for (int q = 0; q < 3; q++) soa[q * L + l] = pts[l][q];
    if (sp) {
        k.value_batch_spec(soa, params.data(), sp, vb);
        k.point_batch_spec(soa, params.data(), sp, pb);
    } else {
        k.value_batch(soa, params.data(), vb);
        k.point_batch(soa, params.data(), pb);
    }
    for (int l = 0; l < L; l++) {
        double v = sp ? k.value_spec(pts[l], params.data(), sp) : k.value(pts[l], params.data()), o[4];
        if (sp) k.point_spec(pts[l], params.data(), sp, o);
        else k.point(pts[l], params.data(), o);
        INFO("lane " << l << " at (" << pts[l][0] << ", " << pts[l][1] << ", " << pts[l][2] << ")"
                     << (sp ? ", specialised" : ""));
        if (!same_double(v, vb[l])) FAIL("value: " << v << " alone, " << vb[l] << " in the batch");
        for (int q = 0; q < 4; q++)
            if (!same_double(o[q], pb[q * L + l]))
                FAIL("point kernel component " << q << ": " << o[q] << " alone, " << pb[q * L + l] << " in the batch");
        (*checked)++;
    }
}

// Both CPUs and both forms of the specialised kernels, the batched ones compiled (JitOptions::point_batches).
template <class F> void each_build(const Graph& g, F f) {
    for (int combo = 0; combo < 4; combo++) {
        Jit::Cpu cpu = both_cpus[combo % 2];
        JitOptions jo;
        jo.spec_loop = combo / 2;
        jo.point_batches = true;
        INFO(cpu_name(cpu) << ", form " << jo.spec_loop);
        Kernels k = kernels(g, cpu, jo);
        REQUIRE(k.point_batch);
        REQUIRE(k.value_batch);
        REQUIRE(bool(k.point_batch_spec) == bool(k.prune));
        REQUIRE(bool(k.value_batch_spec) == bool(k.prune));
        f(k);
        jit(cpu).release(k.handle);
    }
}

// The specialisations that random cells decide, from the root's (with their points).
void check_graph(Rng& rng, const Graph& g, int cells, long* checked, long* specialised) {
    std::vector<double> params = default_params(g);
    each_build(g, [&](const Kernels& k) {
        std::unique_ptr<isf_specs, void (*)(isf_specs*)> specs(nullptr, isf_specs_destroy);
        isf_prune_info info{};
        if (k.prune) {
            info = k.prune->info();
            specs.reset(isf_specs_create(&info, 0));
            REQUIRE(specs);
        }
        std::vector<uint8_t> decided(k.prune ? info.nchoices : 0, ISF_CHOICE_BOTH);
        for (int ci = 0; ci < cells; ci++) {
            isf_raa cell[3];
            random_cell(rng, log_uniform(rng, 1e-2, 10), log_uniform(rng, 1e-6, 1.0), cell);
            double pts[L][3];
            random_lanes(rng, cell, pts);
            check_lanes(k, params, pts, nullptr, checked);
            if (!k.prune) continue;
            inflate_for_samples(cell);
            isf_raa out;
            int n = k.raa_spec(cell, params.data(), isf_specs_get(specs.get(), 0), decided.data(), &out);
            uint32_t id = n ? isf_specs_refine(specs.get(), 0, decided.data()) : 0;
            if (n) (*specialised)++;
            // (the same doubles under a specialisation at any point: the kernels compute the same formula
            // of the decided choices, whether or not they hold there)
            check_lanes(k, params, pts, isf_specs_get(specs.get(), id), checked);
        }
    });
}

} // namespace

TEST_CASE("batched point and value kernels: the one-point kernels' doubles, lane by lane (random graphs)",
          "[property][batch]") {
    Rng rng(9191);
    long checked = 0, specialised = 0;
    int graphs = 12 * property_scale();
    for (int gi = 0; gi < graphs; gi++) {
        GraphGen gen(rng, 2);
        Graph g = gen.make(uniform_int(rng, 5, 8));
        INFO("graph:\n" << print_graph(g));
        check_graph(rng, g, 40, &checked, &specialised);
    }
    CHECK(checked > 0);
    CHECK(specialised > 0); // (the specialised forms were tested where some choice was decided)
}

TEST_CASE("batched point and value kernels: the one-point kernels' doubles, lane by lane (examples)",
          "[property][batch]") {
    // noise (Perlin, sparse, cellular), fractal sums, params, blends, CSG; the level of detail's footprint
    for (const char* f : {"examples/paper/fig4_perlin1.isf", "examples/paper/fig7_sparse.isf",
                          "examples/paper/fig8_cellular.isf", "examples/csg.isf", "examples/lse_blend.isf",
                          "examples/params.isf", "examples/planet/ground.isf"}) {
        INFO(f);
        auto fr = compile_ok(read_text(source_path(f)), f);
        Rng rng(17);
        long checked = 0, specialised = 0;
        check_graph(rng, fr->graph, 6, &checked, &specialised);
        CHECK(checked > 0);
    }
}
