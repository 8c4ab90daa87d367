// The reference interpreter: the graph evaluated node by node, in the point arithmetic (value and
// forward-mode gradient) and in rAA.  Simple and slow; the oracle for the JIT kernels in tests.
#pragma once
#include "graph.hpp"

#include "isf/raa.h"

#include <vector>

namespace isf {

struct PointGrad {
    double value = 0;
    double grad[3] = {0, 0, 0};
};

class Interpreter {
  public:
    explicit Interpreter(const Graph& g);
    PointGrad point(const double p[3], const double* params, size_t output = 0) const;
    isf_raa raa(const isf_raa xyz[3], const double* params, size_t output = 0) const;

  private:
    const Graph& g_;
    std::vector<uint8_t> deps_;
};

} // namespace isf
