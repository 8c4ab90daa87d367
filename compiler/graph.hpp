// The expression graph: a flat SSA list of scalar operations (vec3 is lowered to scalars).  Nodes are
// in topological order: every argument index is smaller than the node's own.  Node 0.. are shared by
// every output; outputs[0] is the surface f.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace isf {

enum class Op : uint8_t {
#define X(name, arity, mnem, res, raa) name,
#include "ops.def"
#undef X
};
constexpr int kOpCount = 0
#define X(name, arity, mnem, res, raa) +1
#include "ops.def"
#undef X
    ;

int op_arity(Op op);
const char* op_name(Op op);
bool op_is_bool(Op op); // result is a boolean
// The rAA rule of op in runtime/raa.c ("isf_raa_add", ...), or nullptr for leaves.
const char* op_raa_symbol(Op op);
// Some argument of op is boolean: And, Or, Not (all), Select (the first).
bool op_arg_is_bool(Op op, int arg);

struct Node {
    Op op = Op::Const;
    int32_t iarg = 0;         // Param: index; PowI: exponent; noise: seed
    uint32_t a = 0, b = 0, c = 0;
    double value = 0;         // Const; Fractal: lacunarity
    double value2 = 0;        // Fractal: gain
    uint8_t kind = 0;         // Worley: ISF_WORLEY_*; Fractal: ISF_FRACTAL_*
    uint8_t count = 0;        // Fractal: octaves
    uint32_t d = 0;           // the fourth argument (FractalLod's footprint; last, so that the others
                              // keep their places in aggregate initialisers); LodDepth (a leaf): 1 + the
                              // param whose magnitude scales its stretch, or 0

    bool operator==(const Node& o) const;
};

struct ParamInfo {
    std::string name;
    double value = 0; // default
};

struct Graph {
    std::vector<Node> nodes;
    std::vector<uint32_t> outputs;
    std::vector<std::string> output_names;
    std::vector<ParamInfo> params;
    // The level of detail's inputs (passes/lod.cpp): 0, or 4 params after the surface's own, at
    // params.size() to params.size() + 3: g (3) and c, so that g . p - c is E pixel footprints at p's
    // depth (the renderer fills them in: isf_kernels.lod).  A kernel's params array holds both.
    uint32_t lod_params = 0;
    size_t kernel_params() const { return params.size() + lod_params; }
    // The params array for the kernels: values (the surface's own, in order; defaults where absent),
    // the level of detail's as 0 (none: the exact surface), then a 0 (never an empty array).
    std::vector<double> kernel_param_array(std::vector<double> values = {}) const {
        for (size_t i = values.size(); i < params.size(); i++) values.push_back(params[i].value);
        values.resize(kernel_params() + 1, 0.0);
        return values;
    }

    uint32_t add(const Node& n) {
        nodes.push_back(n);
        return uint32_t(nodes.size() - 1);
    }
    const Node& operator[](uint32_t i) const { return nodes[i]; }
    size_t size() const { return nodes.size(); }
    // Checks the invariants (arity, topological order, params in range); returns "" or a message.
    std::string verify() const;
};

// LodDepth's stretch under the params (as every kernel computes it: one product).
inline double lod_stretch(const Node& n, const double* params) {
    return n.d ? n.value * __builtin_fabs(params[n.d - 1]) : n.value;
}

// Argument i (0..3) of n.
inline uint32_t arg(const Node& n, int i) { return i == 0 ? n.a : i == 1 ? n.b : i == 2 ? n.c : n.d; }
constexpr int kMaxArity = 4;

// Text form, one node per line: "%3 = mul %1, %2"; outputs last.
std::string print_graph(const Graph& g);

// Which components of the gradient of each node can be non-zero (bit 0: d/dx, 1: d/dy, 2: d/dz): the
// coordinates it depends on, except through piecewise-constant ops (floor) and conditions.  Drives the
// structural zeros of the point kernel's gradient in the interpreter and the code generator alike: an
// absent component is exactly 0, never 0 * inf.
std::vector<uint8_t> gradient_deps(const Graph& g);

} // namespace isf
