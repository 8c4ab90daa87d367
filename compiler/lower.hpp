// Lowering: a resolved Module to the flat expression graph.  Functions are inlined at each call (and
// type-checked there: parameters are generic unless annotated), vec3 values become three scalars,
// lets are shared (lowered once), and only the surface becomes an output.  Settings and param
// defaults are evaluated as constants.
#pragma once
#include <chrono>

#include "graph.hpp"
#include "scene.hpp"

#include "lang/diagnostics.hpp"
#include "lang/resolve.hpp"

namespace isf {

struct LowerLimits {
    // Nodes the graph may reach during lowering (inlining can grow it exponentially).
    size_t max_nodes = 2'000'000;
    // Function calls inlined in all (a call of a function that calls another twice, at many levels,
    // does exponential work even when the graph stays small, e.g. f(x) = g(g(x)) with g the identity).
    size_t max_inlined_calls = 1'000'000;
    // Depth of the lowering's recursion: expression levels summed over the chain of inlined calls
    // (each function body is within the parser's depth limit, but a chain of calls nests them).
    uint32_t max_depth = 100'000;
    // Lowering stops with an error at this time (set by the frontend from its time limit).
    std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
    double seconds = 0; // the time limit the deadline came from, for the message
};

struct Lowered {
    Graph graph; // outputs[0] = the surface
    Scene scene;
};

// Returns false (with diagnostics) on any error.
bool lower(const Module& module, Diagnostics& diags, Lowered& out, LowerLimits limits = {});

// Evaluates node as a constant (point semantics), if it depends on neither the point nor a param.
// On failure, why says what it depends on ("the point" or "param 'r'").
bool const_value(const Graph& g, uint32_t node, double& value, std::string& why);

} // namespace isf
