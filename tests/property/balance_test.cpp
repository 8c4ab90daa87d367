// The balance pass (compiler/passes/balance.cpp): chains of min and max rebuilt as balanced trees give
// the same doubles and gradients as the chains (NaN as NaN; signed zeros and ties included), and their
// rAA ranges stay sound.  The chains' operands are random expressions with many ties, zeros of both
// signs, infinities and NaNs.
#include "random_graph.hpp"
#include "support.hpp"

#include "compiler/passes/passes.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

using namespace isf;
using namespace isf::test;

namespace {


// The depth of the longest path of min/max links from node i.
int chain_depth(const Graph& g, uint32_t i, std::vector<int>& memo) {
    if (memo[i] >= 0) return memo[i];
    const Node& n = g.nodes[i];
    int d = 0;
    if (n.op == Op::Min || n.op == Op::Max)
        d = 1 + std::max(chain_depth(g, n.a, memo), chain_depth(g, n.b, memo));
    else
        for (int k = 0; k < op_arity(n.op); k++) d = std::max(d, chain_depth(g, arg(n, k), memo));
    return memo[i] = d;
}

int depth_of(const Graph& g) {
    std::vector<int> memo(g.size(), -1);
    return chain_depth(g, g.outputs[0], memo);
}

} // namespace

TEST_CASE("balanced min and max chains compute what the chains do", "[property][balance]") {
    Rng rng(99);
    long points = 0, graphs = 0;
    for (int gi = 0; gi < 300; gi++) {
        // a chain of n operands of one op (min or max), each a small expression or a leaf; some shared
        GraphGen gen(rng, 1);
        gen.steps = false;
        Graph& g = gen.g;
        int n = uniform_int(rng, 3, 40);
        Op op = uniform_int(rng, 0, 1) ? Op::Min : Op::Max;
        std::vector<uint32_t> parts;
        for (int i = 0; i < n; i++) {
            int kind = uniform_int(rng, 0, 5);
            uint32_t x;
            if (kind == 0 && !parts.empty()) x = parts[uniform_int(rng, 0, int(parts.size()) - 1)]; // the same part again
            else if (kind == 1) x = g.add({Op::Const, 0, 0, 0, 0, uniform_int(rng, 0, 1) ? 0.0 : -0.0}); // signed zeros
            else if (kind == 2) x = g.add({Op::Floor, 0, gen.scalar(2)}); // ties
            else x = gen.scalar(uniform_int(rng, 0, 3));
            parts.push_back(x);
        }
        uint32_t acc = parts[0];
        for (int i = 1; i < n; i++) acc = g.add({op, 0, acc, parts[i]});
        // sometimes the chain feeds more arithmetic, or a link is also used elsewhere (not inner then)
        if (uniform_int(rng, 0, 2) == 0) acc = g.add({Op::Add, 0, acc, g.add({Op::Mul, 0, parts[1], g.add({Op::VarX})})});
        g.outputs = {acc};
        g.output_names = {"surface"};
        Graph b = balance_minmax(g);
        REQUIRE(b.verify().empty());
        graphs++;
        if (n >= 8) CHECK(depth_of(b) < depth_of(g));
        Interpreter ia(g), ib(b);
        std::vector<double> params = default_params(g);
        const double special[] = {0.0, -0.0, 1.0, -1.0, INFINITY, -INFINITY, NAN, 0.5, 2.0};
        for (int s = 0; s < 100; s++) {
            double p[3];
            for (double& x : p) x = uniform_int(rng, 0, 3) ? uniform(rng, -3, 3) : special[uniform_int(rng, 0, 8)];
            if (s % 5 == 0)
                for (double& x : p) x = std::round(x); // many ties
            PointGrad u = ia.point(p, params.data()), v = ib.point(p, params.data());
            points++;
            INFO("graph:\n" << print_graph(g) << "balanced:\n" << print_graph(b) << "at (" << p[0] << ", " << p[1] << ", "
                            << p[2] << ")");
            REQUIRE(same_double(u.value, v.value));
            for (int k = 0; k < 3; k++) REQUIRE(same_double(u.grad[k], v.grad[k]));
            // the balanced graph's range is sound
            isf_raa cell[3];
            random_cell(rng, 2, log_uniform(rng, 1e-4, 0.5), cell);
            isf_raa inflated[3] = {cell[0], cell[1], cell[2]};
            inflate_for_samples(inflated);
            isf_raa r = ib.raa(inflated, params.data());
            double lo, hi;
            isf_raa_range(&r, &lo, &hi);
            for (const auto& e : cell_samples(rng, 2)) {
                double q[3];
                sample_point(cell, e.data(), q);
                double f = ib.point(q, params.data()).value;
                if (!std::isnan(f)) REQUIRE((lo <= f && f <= hi));
            }
        }
    }
    CHECK(graphs == 300);
    CHECK(points == 30000);
}
