// Gradients of the point kernel against finite differences, for every smooth op, random smooth
// graphs and every example.  Central differences at two step sizes: where they agree with each other
// (the function is smooth there), the analytic gradient must agree with them.
#include "random_graph.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

using namespace isf;
using namespace isf::test;

namespace {

struct FdStats {
    long checked = 0, skipped = 0;
};

// Returns false on a mismatch (reported).
bool check_gradient(const Graph& g, const Kernels& k, const std::vector<double>& params, const double p[3], FdStats& st) {
    double out[4];
    k.point(p, params.data(), out);
    if (!std::isfinite(out[0])) {
        st.skipped++;
        return true;
    }
    for (int i = 0; i < 3; i++) {
        double scale = std::fmax(1.0, std::fabs(p[i]));
        double fd[2];
        for (int s = 0; s < 2; s++) {
            double h = (s == 0 ? 1e-5 : 1e-6) * scale;
            double q1[3] = {p[0], p[1], p[2]}, q2[3] = {p[0], p[1], p[2]};
            q1[i] += h;
            q2[i] -= h;
            double o1[4], o2[4];
            k.point(q1, params.data(), o1);
            k.point(q2, params.data(), o2);
            fd[s] = (o1[0] - o2[0]) / (q1[i] - q2[i]);
        }
        double mag = std::fmax(1.0, std::fabs(fd[0]));
        if (!std::isfinite(fd[0]) || !std::isfinite(fd[1]) || std::fabs(fd[0] - fd[1]) > 1e-5 * mag) {
            st.skipped++; // not smooth here (a kink, a step, a pole): finite differences prove nothing
            continue;
        }
        st.checked++;
        if (!(std::fabs(out[1 + i] - fd[1]) <= 1e-4 * mag)) {
            FAIL_CHECK("d/d" << "xyz"[i] << " at (" << p[0] << ", " << p[1] << ", " << p[2] << "): kernel " << out[1 + i]
                             << ", finite differences " << fd[1] << " (and " << fd[0] << ")\ngraph:\n"
                             << print_graph(g));
            return false;
        }
    }
    return true;
}

} // namespace

TEST_CASE("Gradients of every smooth op match finite differences", "[property][gradient]") {
    Rng rng(5);
    struct Case {
        const char* src;
        double lo, hi; // sampling box
    };
    const Case cases[] = {
        {"surface = x + y * z - z;", -3, 3},
        {"surface = x * y / (z * z + 1);", -3, 3},
        {"surface = -x / y;", 0.5, 3},
        {"surface = x * x + y ^ 3 + z ^ -2;", 0.3, 3},
        {"surface = sqrt(x * y + z);", 0.2, 3},
        {"surface = exp(x - y) + log(z);", 0.1, 3},
        {"surface = sin(x * y) + cos(z);", -3, 3},
        {"param e = 1.7; surface = pow(x, e) + pow(y, z);", 0.2, 3},
        {"surface = abs(x) + min(y, z) + max(x, z) + fract(y * 3);", -3, 3},
        {"surface = if x < y then x * z else y * y;", -3, 3},
        {"surface = length(p) + dot(p, [1, 2, 3]) + cross(p, [0, 1, 0]).x + normalize(p).y;", -3, 3},
        {"surface = mix(x, y, z) + clamp(x, -1, 1) + smoothstep(-1, 1, y) + mod(z, 0.7);", -3, 3},
    };
    FdStats st;
    for (const Case& c : cases) {
        INFO(c.src);
        auto r = compile_ok(c.src);
        Kernels k = kernels(r->graph);
        std::vector<double> params = default_params(r->graph);
        for (int i = 0; i < 400; i++) {
            double p[3] = {uniform(rng, c.lo, c.hi), uniform(rng, c.lo, c.hi), uniform(rng, c.lo, c.hi)};
            if (!check_gradient(r->graph, k, params, p, st)) break;
        }
    }
    INFO("checked " << st.checked << ", skipped " << st.skipped);
    CHECK(st.checked > 10 * st.skipped);
}

TEST_CASE("Gradients of random graphs and of every example match finite differences", "[property][gradient]") {
    Rng rng(6);
    FdStats st;
    for (int gi = 0; gi < 25; gi++) {
        GraphGen gen(rng, 1);
        // No floor or fract: fract(x) of an x beyond 2^52 is 0 in doubles, its derivative 1 in the
        // reals, and finite differences would see only the doubles.  (Both are checked by op above.)
        gen.steps = false;
        Graph g = gen.make(5);
        Kernels k = kernels(g);
        std::vector<double> params = default_params(g);
        for (int i = 0; i < 200; i++) {
            double p[3] = {uniform(rng, -3, 3), uniform(rng, -3, 3), uniform(rng, -3, 3)};
            if (!check_gradient(g, k, params, p, st)) break;
        }
        jit().release(k.handle);
    }
    for (const auto& entry : std::filesystem::recursive_directory_iterator(source_path("examples"))) {
        if (entry.path().extension() != ".isf") continue;
        INFO(entry.path().string());
        auto r = compile_ok(read_text(entry.path().string()), entry.path().string());
        Kernels k = kernels(r->graph);
        std::vector<double> params = default_params(r->graph);
        for (int i = 0; i < 300; i++) {
            double p[3] = {uniform(rng, -2, 2), uniform(rng, -2, 2), uniform(rng, -2, 2)};
            if (!check_gradient(r->graph, k, params, p, st)) break;
        }
        jit().release(k.handle);
    }
    INFO("checked " << st.checked << ", skipped " << st.skipped);
    CHECK(st.checked > 2 * st.skipped);
}
