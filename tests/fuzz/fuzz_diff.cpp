// libFuzzer target: a differential test of the JIT kernels against the reference interpreter.  The
// fuzzer's bytes are read as a program that builds an expression graph (any op of compiler/ops.def,
// arguments of the right type chosen among the nodes built so far), then as the points and rAA cells to
// evaluate it at.  The two must agree under the rules of tests/unit/conformance_test.cpp (same doubles,
// NaN = NaN, +0 != -0, top = top) in both arithmetics; a mismatch aborts.
#include "fuzz_support.hpp"

#include "isf/noise.h"
#include "random_graph.hpp"

using namespace isf;
using namespace isf::fuzz;

namespace {

constexpr size_t kMaxNodes = 96; // keeps one input's JIT cost to a few milliseconds

struct Builder {
    Bytes& in;
    Graph g;
    std::vector<uint32_t> scalars, bools;

    explicit Builder(Bytes& b) : in(b) {}

    uint32_t add(const Node& n) {
        uint32_t id = g.add(n);
        (op_is_bool(n.op) ? bools : scalars).push_back(id);
        return id;
    }
    uint32_t pick_scalar() { return scalars[in.u8() % scalars.size()]; }
    uint32_t pick_bool() {
        if (bools.empty()) return add({Op::Lt, 0, pick_scalar(), pick_scalar()});
        return bools[in.u8() % bools.size()];
    }

    void build() {
        int nparams = in.u8() % 4;
        for (int i = 0; i < nparams; i++) g.params.push_back({"p" + std::to_string(i), in.number()});
        g.lod_params = 4; // (the level of detail's inputs: fuzz_support.hpp gives them values that cut)
        add({Op::VarX});
        add({Op::VarY});
        add({Op::VarZ});
        while (!in.empty() && g.size() < kMaxNodes) {
            Op op = Op(in.u8() % kOpCount);
            Node n{op};
            switch (op) {
            case Op::Const: n.value = in.number(); break;
            case Op::BConst: n.value = in.u8() & 1; break;
            case Op::Param:
                if (nparams == 0) n.op = Op::Const, n.value = in.number();
                else n.iarg = in.u8() % nparams;
                break;
            case Op::VarX:
            case Op::VarY:
            case Op::VarZ: break;
            case Op::LodDepth: // the footprint leaf: its stretch, maybe times a param's magnitude
                n.iarg = nparams;
                n.value = in.number();
                n.d = nparams ? in.u8() % uint32_t(nparams + 1) : 0;
                break;
            default: {
                int ar = op_arity(op);
                uint32_t args[4] = {0, 0, 0, 0};
                for (int k = 0; k < ar; k++) args[k] = op_arg_is_bool(op, k) ? pick_bool() : pick_scalar();
                n.a = args[0], n.b = args[1], n.c = args[2], n.d = ar > 3 ? args[3] : 0;
                if (op == Op::PowI) n.iarg = int(int8_t(in.u8())) % 40;
                bool fractal = op == Op::Fractal || op == Op::FractalLod;
                if (op == Op::Perlin || op == Op::Sparse || op == Op::Worley || fractal) n.iarg = in.u8();
                if (op == Op::Worley) n.kind = in.u8() % 3;
                if (fractal) {
                    // the lowering's rules: 1..64 octaves, lacunarity positive and finite, gain finite and >= 0
                    n.kind = in.u8() % 3;
                    n.count = uint8_t(1 + in.u8() % 12);
                    double lac = std::fabs(in.number()), gain = std::fabs(in.number());
                    n.value = lac > 0 && std::isfinite(lac) ? lac : 2.0;
                    n.value2 = std::isfinite(gain) ? gain : 0.5;
                }
            }
            }
            add(n);
        }
        g.outputs = {scalars.back()};
        g.output_names = {"surface"};
    }
};

} // namespace

// The unit test tests/unit/fuzz_regressions_test.cpp includes this file with another entry name.
#ifndef ISF_FUZZ_ENTRY
#define ISF_FUZZ_ENTRY LLVMFuzzerTestOneInput
#endif
extern "C" int ISF_FUZZ_ENTRY(const uint8_t* data, size_t size) {
    // The first half of the input builds the graph, the second half gives the points and cells.
    size_t half = size / 2;
    Bytes graph_bytes{data, half}, eval_bytes{data + half, size - half};
    Builder b(graph_bytes);
    b.build();
    std::string bad = b.g.verify();
    if (!bad.empty()) {
        std::fprintf(stderr, "fuzz_diff built a bad graph: %s\n%s", bad.c_str(), print_graph(b.g).c_str());
        std::abort();
    }
    Diff d(b.g);
    // The JIT costs ~30 ms a graph under the sanitizers, evaluations microseconds: each graph is
    // evaluated on the conformance test's grid of special values, on random points and cells (a
    // generator seeded by the input, so a crash replays), then on the points and cells of the input.
    static const double specials[] = {0.0,  -0.0,  1.0,  -1.0, 0.5,  -0.5, 2.0,  3.0,      -2.5,      1e-310, -1e-310, DBL_MIN,
                                      1e-20, 1e20, 1e308, -1e308, 710.0, -745.0, 1e300, 6.4e6, INFINITY, -INFINITY, NAN, 0.1};
    uint64_t seed = 1469598103934665603ull;
    for (size_t i = 0; i < size; i++) seed = (seed ^ data[i]) * 1099511628211ull;
    test::Rng rng(seed);
    for (double a : specials)
        for (double c : specials) {
            double p[3] = {a, c, test::uniform(rng, -2, 2)};
            d.point(p);
        }
    for (int i = 0; i < 64; i++) {
        double p[3] = {test::uniform(rng, -4, 4), test::uniform(rng, -4, 4), test::uniform(rng, -4, 4)};
        d.point(p);
    }
    for (int i = 0; i < 64; i++) {
        isf_raa xyz[3];
        test::random_cell(rng, test::log_uniform(rng, 1e-3, 1e3), test::log_uniform(rng, 1e-9, 1e2), xyz);
        d.raa(xyz);
    }
    for (double a : specials) {
        isf_raa xyz[3] = {{a, 0, 0, 0, 0}, {1.0, 0.25, 0, 0, 0}, {a, 0, 0, 1e-3, 1e-3}};
        d.raa(xyz);
    }
    for (int i = 0; i < 16 && !eval_bytes.empty(); i++) {
        double p[3] = {eval_bytes.number(), eval_bytes.number(), eval_bytes.number()};
        d.point(p);
    }
    isf_raa cell[3] = {{0.25, 0.5, 0, 0, 0.01}, {-1, 0, 0.5, 0, 0.01}, {2, 0, 0, 0.5, 0.01}};
    d.raa(cell);
    for (int i = 0; i < 16 && !eval_bytes.empty(); i++) {
        isf_raa xyz[3];
        for (auto& c : xyz) {
            c.c = eval_bytes.number();
            c.u = eval_bytes.number();
            c.v = eval_bytes.number();
            c.t = eval_bytes.number();
            c.k = std::fabs(eval_bytes.number()); // the private radius is never negative
        }
        d.raa(xyz);
    }
    return 0;
}
