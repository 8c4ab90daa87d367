// The pass pipeline: dead code, then constant folding, simplification and CSE to a fixed point.
#pragma once
#include "graph.hpp"

#include <functional>

namespace isf {

// Always run in full: the language defines pow with a constant integer exponent (after folding) as
// binary powering, so folding and simplification are part of the semantics, not an option.
struct PipelineOptions {
    int max_rounds = 8;
    bool lod = true; // FractalLod for the fractal sums (passes/lod.cpp): the kernels take 4 more params
};

// Calls after_each(pass name, graph) after every pass when given (isfc emit-ir --after-each).
Graph run_pipeline(Graph g, const PipelineOptions& opt = {},
                   const std::function<void(const char*, const Graph&)>& after_each = {});

} // namespace isf
