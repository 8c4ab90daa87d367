// Soundness of whole rAA kernels: for random expression graphs (depth >= 6) and for every example,
// on random cells of radius 1e-9 to 1e3, every sampled point value (64 corners and interior points of
// each cell, from the point kernel) lies inside the range of the rAA kernel.  ISF_PROPERTY_SCALE=N runs
// N times as many cells.
#include "random_graph.hpp"
#include "support.hpp"

#include "compiler/interval.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>

using namespace isf;
using namespace isf::test;

namespace {


struct Stats {
    long cells = 0, samples = 0, violations = 0, top = 0;
};

// Checks one cell; returns false on a violation (reported).
bool check_cell(const Graph& g, const Kernels& k, const std::vector<double>& params, const isf_raa cell[3], Rng& rng,
                Stats& st) {
    isf_raa xyz[3] = {cell[0], cell[1], cell[2]};
    inflate_for_samples(xyz);
    isf_raa r;
    k.raa(xyz, params.data(), &r);
    double lo, hi;
    isf_raa_range(&r, &lo, &hi);
    st.cells++;
    if (isf_raa_is_top(&r)) st.top++;
    for (const auto& e : cell_samples(rng, 8)) {
        double p[3], out[4];
        sample_point(cell, e.data(), p);
        k.point(p, params.data(), out);
        st.samples++;
        double v = out[0];
        if (std::isnan(v)) continue;
        if (!(lo <= v && v <= hi)) {
            st.violations++;
            FAIL_CHECK("rAA range [" << lo << ", " << hi << "] misses f(" << p[0] << ", " << p[1] << ", " << p[2]
                                     << ") = " << v << "\n cell x " << show_raa(cell[0]) << "\n      y " << show_raa(cell[1])
                                     << "\n      z " << show_raa(cell[2]) << "\n result " << show_raa(r) << "\ngraph:\n"
                                     << print_graph(g));
            return false;
        }
    }
    return true;
}

} // namespace

TEST_CASE("rAA kernels of random expression graphs enclose every sample", "[property][soundness]") {
    Rng rng(2024);
    Stats st;
    int graphs = 40 * property_scale();
    int cells_per_graph = 1500;
    for (int gi = 0; gi < graphs && st.violations == 0; gi++) {
        GraphGen gen(rng, 2);
        Graph g = gen.make(uniform_int(rng, 6, 8));
        Kernels k = kernels(g);
        std::vector<double> params = default_params(g);
        for (int ci = 0; ci < cells_per_graph; ci++) {
            isf_raa cell[3];
            // most cells small (as in rendering), a third of them from 1 to 1e3
            double scale = log_uniform(rng, 1e-2, 1e2);
            double radius = uniform_int(rng, 0, 2) ? log_uniform(rng, 1e-9, 1.0) : log_uniform(rng, 1.0, 1e3);
            random_cell(rng, scale, radius, cell);
            if (!check_cell(g, k, params, cell, rng, st)) break;
        }
        jit().release(k.handle);
    }
    INFO("cells " << st.cells << ", samples " << st.samples << ", top " << st.top);
    CHECK(st.violations == 0);
    CHECK(st.cells >= 60000 * property_scale());
    // The generator must not degenerate into ranges that are always the whole line.
    CHECK(st.top < st.cells / 2);
}

TEST_CASE("rAA kernels of every example enclose every sample", "[property][soundness]") {
    Rng rng(31337);
    Stats st;
    int n_examples = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(source_path("examples"))) {
        if (entry.path().extension() != ".isf") continue;
        n_examples++;
        INFO(entry.path().string());
        auto r = compile_ok(read_text(entry.path().string()), entry.path().string());
        Kernels k = kernels(r->graph);
        std::vector<double> params = default_params(r->graph);
        int cells = 8000 * property_scale();
        for (int ci = 0; ci < cells; ci++) {
            isf_raa cell[3];
            double radius = log_uniform(rng, 1e-9, 1e3);
            random_cell(rng, 3.0, radius, cell);
            if (!check_cell(r->graph, k, params, cell, rng, st)) break;
        }
        jit().release(k.handle);
    }
    INFO("examples " << n_examples << ", cells " << st.cells << ", samples " << st.samples << ", top " << st.top);
    CHECK(n_examples >= 1);
    CHECK(st.violations == 0);
}

TEST_CASE("The interval baseline encloses every sample too", "[property][soundness]") {
    // bench/tightness compares rAA with it: an unsound baseline would make that comparison unfair.
    Rng rng(4242);
    long cells = 0, violations = 0;
    for (int gi = 0; gi < 20 && violations == 0; gi++) {
        GraphGen gen(rng, 2);
        Graph g = gen.make(6);
        Kernels k = kernels(g);
        std::vector<double> params = default_params(g);
        for (int ci = 0; ci < 500 && violations == 0; ci++) {
            isf_raa cell[3];
            random_cell(rng, log_uniform(rng, 1e-2, 1e2), log_uniform(rng, 1e-9, 1e2), cell);
            Interval box[3];
            for (int i = 0; i < 3; i++) {
                double R = std::fabs(cell[i].u) + std::fabs(cell[i].v) + std::fabs(cell[i].t) + cell[i].k;
                R += 8 * 0x1p-53 * (std::fabs(cell[i].c) + R) + 1e-300;
                box[i] = {cell[i].c - R, cell[i].c + R};
            }
            Interval iv = eval_interval(g, box, params.data());
            cells++;
            for (const auto& e : cell_samples(rng, 8)) {
                double p[3], out[4];
                sample_point(cell, e.data(), p);
                k.point(p, params.data(), out);
                if (std::isnan(out[0])) continue;
                if (!(iv.lo <= out[0] && out[0] <= iv.hi)) {
                    violations++;
                    FAIL_CHECK("interval [" << iv.lo << ", " << iv.hi << "] misses " << out[0] << "\ngraph:\n" << print_graph(g));
                    break;
                }
            }
        }
        jit().release(k.handle);
    }
    CHECK(violations == 0);
    CHECK(cells >= 10000);
}
