// Conformance: the JIT kernels against the reference interpreter, for every op and for random graphs,
// on ordinary and special inputs (+-0, subnormals, huge, NaN, infinities).  The two must give the same
// doubles (NaN matching NaN; +0 and -0 told apart), in both arithmetics.
#include "random_graph.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cfloat>
#include <functional>
#include <cmath>
#include <cstring>
#include <limits>

using namespace isf;
using namespace isf::test;

namespace {

const double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kSpecials[] = {0.0,   -0.0, 1.0,    -1.0,  0.5,   -0.5,  2.0,   3.0,    -2.5,   1e-310, -1e-310, DBL_MIN,
                            1e-20, 1e20, 1e308, -1e308, 710.0, -745.0, 1e300, 6.4e6, kInf,  -kInf,  kNaN,   0.1};

bool same(double a, double b) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    return std::memcmp(&a, &b, sizeof a) == 0;
}
bool same_raa(const isf_raa& a, const isf_raa& b) {
    // top is top, whatever its other coefficients
    if (isf_raa_is_top(&a) || isf_raa_is_top(&b)) return isf_raa_is_top(&a) && isf_raa_is_top(&b);
    return same(a.c, b.c) && same(a.u, b.u) && same(a.v, b.v) && same(a.t, b.t) && same(a.k, b.k);
}

std::string show(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a (%.17g)", v, v);
    return buf;
}
std::string show(const isf_raa& r) {
    return "{c " + show(r.c) + ", u " + show(r.u) + ", v " + show(r.v) + ", t " + show(r.t) + ", k " + show(r.k) + "}";
}

// The JIT's code for one CPU against the interpreter (the natively compiled rules and libm): every
// double the same, NaN as NaN (the sign and payload of a NaN are the instructions' choice, and differ
// between CPUs).  Run for the host CPU and for the baseline (--cpu generic): the suite must pass on any
// CPU of the architecture.
struct Checker {
    Graph g;
    Jit::Cpu cpu;
    Kernels k;
    Interpreter interp;
    std::vector<double> params;
    Checker(Graph graph, Jit::Cpu c)
        : g(std::move(graph)), cpu(c), k(kernels(g, c)), interp(g), params(default_params(g)) {}
    ~Checker() { jit(cpu).release(k.handle); }
    Checker(const Checker&) = delete;
    Checker& operator=(const Checker&) = delete;

    void point(const double p[3]) {
        double out[4];
        k.point(p, params.data(), out);
        PointGrad r = interp.point(p, params.data());
        double want[4] = {r.value, r.grad[0], r.grad[1], r.grad[2]};
        for (int i = 0; i < 4; i++) {
            if (!same(out[i], want[i])) {
                FAIL_CHECK("point kernel " << (i == 0 ? "value" : "gradient") << " differs at p = (" << show(p[0]) << ", "
                                           << show(p[1]) << ", " << show(p[2]) << "):\n  JIT    " << show(out[i])
                                           << "\n  interp " << show(want[i]) << "\ngraph:\n"
                                           << print_graph(g));
                return;
            }
        }
    }
    // The batched kernel too: a batch of 1 to ISF_LANES cells (this one last, the ones before it in the
    // lanes before), every lane the doubles of the one-cell kernel (its hull too).
    std::vector<std::array<isf_raa, 3>> recent;
    int batches = 0;
    void batch(const isf_raa xyz[3]) {
        recent.push_back({xyz[0], xyz[1], xyz[2]});
        if (recent.size() > size_t(ISF_LANES)) recent.erase(recent.begin());
        int n = 1 + batches++ % ISF_LANES;
        if (n > int(recent.size())) n = int(recent.size());
        isf_raa_lanes in[3], out;
        for (int i = 0; i < n; i++)
            for (int j = 0; j < 3; j++) isf_raa_lane_set(&in[j], i, &recent[recent.size() - size_t(n) + size_t(i)][size_t(j)]);
        k.raa_batch(n, in, params.data(), &out);
        for (int i = 0; i < n; i++) {
            const auto& cell = recent[recent.size() - size_t(n) + size_t(i)];
            isf_raa want, got;
            k.raa(cell.data(), params.data(), &want);
            isf_raa_lane_get(&out, i, &got);
            bool ok = same(got.c, want.c) && same(got.u, want.u) && same(got.v, want.v) && same(got.t, want.t) &&
                      same(got.k, want.k) && same(got.lo, want.lo) && same(got.hi, want.hi);
            if (!ok) {
                FAIL_CHECK("batched rAA kernel differs in lane " << i << " of " << n << " on the cell x " << show(cell[0])
                                                                 << "\n y " << show(cell[1]) << "\n z " << show(cell[2])
                                                                 << ":\n  batch " << show(got) << " [" << got.lo << ", "
                                                                 << got.hi << "]\n  one   " << show(want) << " ["
                                                                 << want.lo << ", " << want.hi << "]\ngraph:\n"
                                                                 << print_graph(g));
                return;
            }
        }
    }
    void raa(const isf_raa xyz[3]) {
        batch(xyz);
        isf_raa got;
        k.raa(xyz, params.data(), &got);
        isf_raa want = interp.raa(xyz, params.data());
        if (!same_raa(got, want))
            FAIL_CHECK("rAA kernel differs on the cell x " << show(xyz[0]) << "\n y " << show(xyz[1]) << "\n z "
                                                            << show(xyz[2]) << ":\n  JIT    " << show(got) << "\n  interp "
                                                            << show(want) << "\ngraph:\n"
                                                            << print_graph(g));
    }
};

Graph graph_of(const std::function<uint32_t(Graph&, uint32_t, uint32_t, uint32_t)>& body, int nparams = 0) {
    Graph g;
    uint32_t x = g.add({Op::VarX}), y = g.add({Op::VarY}), z = g.add({Op::VarZ});
    for (int i = 0; i < nparams; i++) g.params.push_back({"q" + std::to_string(i), 1.5});
    g.outputs = {body(g, x, y, z)};
    g.output_names = {"surface"};
    REQUIRE(g.verify() == "");
    return g;
}

void exercise(Checker& c, Rng& rng) {
    for (double a : kSpecials)
        for (double b : kSpecials) {
            double p[3] = {a, b, uniform(rng, -2, 2)};
            c.point(p);
        }
    for (int i = 0; i < 300; i++) {
        double p[3] = {uniform(rng, -4, 4), uniform(rng, -4, 4), uniform(rng, -4, 4)};
        c.point(p);
    }
    for (int i = 0; i < 300; i++) {
        isf_raa xyz[3];
        random_cell(rng, log_uniform(rng, 1e-3, 1e3), log_uniform(rng, 1e-9, 1e2), xyz);
        c.raa(xyz);
    }
    for (double a : kSpecials) {
        isf_raa xyz[3] = {{a, 0, 0, 0, 0}, {1.0, 0.25, 0, 0, 0}, {a, 0, 0, 1e-3, 1e-3}};
        c.raa(xyz);
    }
}

} // namespace

TEST_CASE("JIT and interpreter agree on every op", "[unit][conformance]") {
    Rng rng(12345);
    for (int oi = 0; oi < kOpCount; oi++) {
        Op op = Op(oi);
        int ar = op_arity(op);
        if (ar == 0) continue;
        INFO("op " << op_name(op));
        std::vector<Graph> graphs;
        if (op_is_bool(op)) {
            // a condition, seen through a select
            auto cmp = [](Graph& g, Op o, uint32_t a, uint32_t b) { return g.add({o, 0, a, b}); };
            graphs.push_back(graph_of([&](Graph& g, uint32_t x, uint32_t y, uint32_t z) {
                uint32_t c1 = cmp(g, Op::Lt, x, y), c2 = cmp(g, Op::Ge, y, z);
                uint32_t c = op == Op::Not ? g.add({Op::Not, 0, c1})
                             : (op == Op::And || op == Op::Or) ? g.add({op, 0, c1, c2})
                                                               : cmp(g, op, x, y);
                return g.add({Op::Select, 0, c, z, g.add({Op::Neg, 0, z})});
            }));
        } else if (op == Op::Select) {
            graphs.push_back(graph_of([&](Graph& g, uint32_t x, uint32_t y, uint32_t z) {
                uint32_t c = g.add({Op::Le, 0, x, y});
                return g.add({Op::Select, 0, c, g.add({Op::Mul, 0, x, z}), g.add({Op::Sin, 0, y})});
            }));
        } else if (op == Op::PowI) {
            for (int n : {-3, -2, -1, 0, 1, 2, 3, 4, 7, 16, 31})
                graphs.push_back(graph_of([&](Graph& g, uint32_t x, uint32_t, uint32_t) { return g.add({Op::PowI, n, x}); }));
        } else if (ar == 1) {
            graphs.push_back(graph_of([&](Graph& g, uint32_t x, uint32_t, uint32_t) { return g.add({op, 0, x}); }));
        } else {
            graphs.push_back(graph_of([&](Graph& g, uint32_t x, uint32_t y, uint32_t) { return g.add({op, 0, x, y}); }));
            // constant operands (the rAA kernel specialises mul and div by constants)
            graphs.push_back(graph_of([&](Graph& g, uint32_t x, uint32_t, uint32_t) {
                return g.add({op, 0, x, g.add({Op::Const, 0, 0, 0, 0, 0.75})});
            }));
            graphs.push_back(graph_of([&](Graph& g, uint32_t, uint32_t y, uint32_t) {
                return g.add({op, 0, g.add({Op::Const, 0, 0, 0, 0, -2.0}), y});
            }));
            // a param operand, on either side (the rAA kernel specialises mul by a parameter)
            graphs.push_back(graph_of([&](Graph& g, uint32_t x, uint32_t, uint32_t) { return g.add({op, 0, x, g.add({Op::Param, 0})}); }, 1));
            graphs.push_back(graph_of([&](Graph& g, uint32_t, uint32_t y, uint32_t) { return g.add({op, 0, g.add({Op::Param, 0}), y}); }, 1));
        }
        for (Graph& g : graphs)
            for (Jit::Cpu cpu : both_cpus) {
                INFO(cpu_name(cpu));
                Checker c(g, cpu);
                exercise(c, rng);
            }
    }
}

TEST_CASE("JIT and interpreter agree on random expression graphs", "[unit][conformance]") {
    Rng rng(777);
    for (int gi = 0; gi < 40; gi++) {
        GraphGen gen(rng, 2);
        Graph g = gen.make(6);
        REQUIRE(g.verify() == "");
        for (Jit::Cpu cpu : both_cpus) {
            INFO(cpu_name(cpu));
            Checker c(g, cpu);
            for (int i = 0; i < 200; i++) {
                double p[3] = {uniform(rng, -3, 3), uniform(rng, -3, 3), uniform(rng, -3, 3)};
                c.point(p);
            }
            for (int i = 0; i < 200; i++) {
                isf_raa xyz[3];
                random_cell(rng, log_uniform(rng, 1e-2, 1e2), log_uniform(rng, 1e-9, 1e1), xyz);
                c.raa(xyz);
            }
        }
    }
}

TEST_CASE("Optimised graphs compute what the lowered graph computes", "[unit][conformance]") {
    // The passes must not change a single double: compare the interpreter before and after them.
    Rng rng(99);
    const char* sources[] = {
        "surface = length(p) - 1;",
        "surface = smooth_union(sphere(p, 1), box(translate(p, [1, 0, 0]), [0.5, 0.5, 0.5]), 0.3);",
        // (pow with a constant integer exponent is powi by definition: the lowered graph is not its
        // reference, so it is left out here)
        "param k = 2; surface = x * 1 + y / 4 - z * z + pow(y, k) - (0 - x) + -(-z) + x / -1 + y * -1;",
        "surface = if x < y then min(x, z) else max(-y, abs(-z)) * 2 - (x + -0) - (y - 0);",
        "surface = torus(rotate(p, [1, 1, 0], 0.5), 1, 0.25) + mod(x, 0.5) + fract(y) + floor(z);",
        // the level of detail's pass: without one, the plain sums' doubles
        "param f = 3; surface = length(p) - 1 - 0.2 * fbm(p * f, 7, 2, 0.5) - 0.1 * ridged(p / 2 + [1, 0, 0], 4, 1.9, 0.6);",
    };
    for (const char* src : sources) {
        INFO(src);
        Graph lowered;
        FrontendOptions opt;
        opt.after_each = [&](const char* pass, const Graph& g) {
            if (std::string(pass) == "lowered") lowered = g;
        };
        auto r = compile_source("t.isf", src, opt);
        REQUIRE(r->ok);
        Interpreter before(lowered), after(r->graph);
        std::vector<double> params = default_params(r->graph);
        for (int i = 0; i < 500; i++) {
            double p[3] = {uniform(rng, -3, 3), uniform(rng, -3, 3), uniform(rng, -3, 3)};
            PointGrad a = before.point(p, params.data()), b = after.point(p, params.data());
            CHECK(same(a.value, b.value));
            for (int k = 0; k < 3; k++) CHECK(same(a.grad[k], b.grad[k]));
        }
    }
}
