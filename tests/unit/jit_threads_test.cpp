// The JIT compiles the kernels side by side on JitOptions::threads threads, in modules packed per thread
// (compiler/jit.cpp): the kernels must compute the same doubles whatever the thread count.  Every
// kernel (plain, batched, specialised) of surfaces with every kind of operation, noise and choices,
// compiled on 1 and on 4 threads, on both instruction sets, compared bit for bit at random points and
// cells.
#include "random_graph.hpp"
#include "support.hpp"

#include "compiler/prune.hpp"
#include "isf/spec.h"

#include <catch2/catch.hpp>

#include <memory>
#include <thread>
#include <vector>

using namespace isf;
using namespace isf::test;

namespace {

Kernels compiled(const Graph& g, Jit::Cpu cpu, int threads, JitTimings* t = nullptr) {
    JitOptions jo;
    jo.threads = threads;
    return kernels(g, cpu, jo, t);
}

} // namespace

TEST_CASE("JIT: kernels compiled on 1 and 4 threads compute the same doubles", "[unit][jit]") {
    const char* files[] = {"tests/unit/aot_ops.isf", "examples/csg.isf", "examples/paper/fig4_perlin1.isf",
                           "examples/blend.isf"};
    Rng rng(20261224);
    for (const char* file : files) {
        INFO(file);
        auto fr = compile_ok(read_text(std::string(ISF_SOURCE_DIR) + "/" + file), file);
        const Graph& g = fr->graph;
        std::vector<double> params = default_params(g);
        for (Jit::Cpu cpu : both_cpus) {
            INFO(cpu_name(cpu));
            JitTimings t1, t4;
            Kernels a = compiled(g, cpu, 1, &t1), b = compiled(g, cpu, 4, &t4);
            CHECK(t1.threads == 1);
            CHECK(t4.threads > 1); // (at least four kernels: more than one thread to share them)
            REQUIRE(a.point);
            REQUIRE(b.point);
            REQUIRE(bool(a.raa_batch) == bool(b.raa_batch));
            REQUIRE(bool(a.prune) == bool(b.prune));
            std::unique_ptr<isf_specs, void (*)(isf_specs*)> specs(nullptr, isf_specs_destroy);
            std::vector<uint8_t> da, db;
            if (a.prune) {
                isf_prune_info info = a.prune->info();
                specs.reset(isf_specs_create(&info, 0));
                REQUIRE(specs);
                da.assign(info.nchoices, ISF_CHOICE_BOTH);
                db = da;
            }
            int compared = 0;
            for (int i = 0; i < 64; i++) {
                // points: the point and value kernels, plain and specialised
                double p[3];
                for (double& c : p) c = uniform(rng, -2, 2);
                double oa[4], ob[4];
                a.point(p, params.data(), oa);
                b.point(p, params.data(), ob);
                for (int c = 0; c < 4; c++) REQUIRE(same_double(oa[c], ob[c]));
                REQUIRE(same_double(a.value(p, params.data()), b.value(p, params.data())));
                // cells: the rAA kernel one a call and in a batch
                isf_raa cell[3];
                random_cell(rng, log_uniform(rng, 1e-2, 4), log_uniform(rng, 1e-6, 1.0), cell);
                isf_raa ra, rb;
                a.raa(cell, params.data(), &ra);
                b.raa(cell, params.data(), &rb);
                REQUIRE(same_raa_bits(ra, rb));
                if (a.raa_batch) {
                    isf_raa_lanes xyz[3], la, lb;
                    int n = 1 + i % ISF_LANES;
                    for (int l = 0; l < n; l++) {
                        isf_raa c[3];
                        random_cell(rng, log_uniform(rng, 1e-2, 4), log_uniform(rng, 1e-6, 1.0), c);
                        for (int k = 0; k < 3; k++) isf_raa_lane_set(&xyz[k], l, &c[k]);
                    }
                    a.raa_batch(n, xyz, params.data(), &la);
                    b.raa_batch(n, xyz, params.data(), &lb);
                    for (int l = 0; l < n; l++) {
                        isf_raa x, y;
                        isf_raa_lane_get(&la, l, &x);
                        isf_raa_lane_get(&lb, l, &y);
                        REQUIRE(same_raa_bits(x, y));
                    }
                }
                if (a.prune) {
                    const isf_spec* root = isf_specs_get(specs.get(), 0);
                    a.point_spec(p, params.data(), root, oa);
                    b.point_spec(p, params.data(), root, ob);
                    for (int c = 0; c < 4; c++) REQUIRE(same_double(oa[c], ob[c]));
                    REQUIRE(same_double(a.value_spec(p, params.data(), root), b.value_spec(p, params.data(), root)));
                    int na = a.raa_spec(cell, params.data(), root, da.data(), &ra);
                    int nb = b.raa_spec(cell, params.data(), root, db.data(), &rb);
                    REQUIRE(na == nb);
                    REQUIRE(same_raa_bits(ra, rb));
                    REQUIRE(da == db);
                    std::fill(da.begin(), da.end(), uint8_t(ISF_CHOICE_BOTH));
                    std::fill(db.begin(), db.end(), uint8_t(ISF_CHOICE_BOTH));
                }
                compared++;
            }
            CHECK(compared == 64);
            jit(cpu).release(a.handle);
            jit(cpu).release(b.handle);
        }
    }
}

TEST_CASE("JIT: compiles on several threads while other threads compile too", "[unit][jit]") {
    // Jit::compile is thread-safe (one compile at a time, each on its own compile threads): four
    // callers at once, as the REPL's and the C API's users may, each get working kernels.
    auto fr = compile_ok(read_text(std::string(ISF_SOURCE_DIR) + "/examples/csg.isf"), "csg.isf");
    const Graph& g = fr->graph;
    std::vector<double> params = default_params(g);
    Kernels ref = compiled(g, Jit::Cpu::Host, 1);
    double p[3] = {0.25, -0.5, 0.125}, want = ref.value(p, params.data());
    std::vector<Kernels> got(4);
    std::vector<std::string> errs(4);
    std::vector<std::thread> callers;
    for (int i = 0; i < 4; i++)
        callers.emplace_back([&, i] {
            JitOptions jo;
            jo.threads = 2;
            if (!jit(Jit::Cpu::Host).compile(g, got[i], errs[i], nullptr, jo)) got[i] = Kernels{};
        });
    for (auto& t : callers) t.join();
    for (int i = 0; i < 4; i++) {
        INFO(errs[i]);
        REQUIRE(got[i].value);
        CHECK(same_double(got[i].value(p, params.data()), want));
        jit(Jit::Cpu::Host).release(got[i].handle);
    }
    jit(Jit::Cpu::Host).release(ref.handle);
}
