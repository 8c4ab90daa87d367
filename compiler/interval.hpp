// Plain interval arithmetic over the graph, with outward rounding: the baseline the rAA kernel is
// measured against (bench/tightness), not used for rendering.  Same point semantics as point_ops.hpp.
#pragma once
#include "graph.hpp"

namespace isf {

struct Interval {
    double lo, hi; // lo > hi never; NaN-free; [-inf, inf] when unknown
};

// Encloses every value of outputs[output] for points in the box xyz.
Interval eval_interval(const Graph& g, const Interval xyz[3], const double* params, size_t output = 0);

} // namespace isf
