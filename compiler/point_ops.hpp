// The point semantics of every graph op: the reference definition that lang/REFERENCE.md documents.
// Used by constant folding, the interpreter and constant evaluation; the point kernel's code generator
// emits the same operations (tests/unit/conformance checks they agree).  Booleans are 0.0 and 1.0.
#pragma once
#include "graph.hpp"

#include "isf/noise.h"

#include <cfloat>
#include <cmath>

namespace isf {

// x^n by binary powering (square and multiply, low bit first); n < 0 gives 1 / x^|n|.
inline double powi(double x, int n) {
    unsigned e = n < 0 ? 0u - unsigned(n) : unsigned(n);
    double r = 1.0, b = x;
    while (e) {
        if (e & 1u) r *= b;
        e >>= 1;
        if (e) b *= b;
    }
    return n < 0 ? 1.0 / r : r;
}

// The language's log clamp: log(x) = log(DBL_MIN) for x < DBL_MIN (never -inf, never NaN but for NaN).
inline double log_clamped(double x) { return x < DBL_MIN ? std::log(DBL_MIN) : std::log(x); }

// The noise ops at the point p (runtime/noise.c), with the gradient when grad is not null.
// (F: FractalLod's footprint, its argument d)
inline double noise_op(const Node& n, const double p[3], double grad[3], double F = 0) {
    switch (n.op) {
    case Op::Perlin: return isf_perlin(p, n.iarg, grad);
    case Op::Sparse: return isf_sparse(p, n.iarg, grad);
    case Op::Worley: return isf_worley(p, n.kind, n.iarg, grad);
    case Op::Fractal: return isf_fractal(p, n.kind, n.count, n.value, n.value2, n.iarg, grad);
    case Op::FractalLod: return isf_fractal_lod(p, F, n.kind, n.count, n.value, n.value2, n.iarg, grad);
    default: return NAN;
    }
}

inline double point_op(const Node& n, double a, double b, double c, double d = 0) {
    switch (n.op) {
    case Op::Const:
    case Op::BConst: return n.value;
    case Op::Param:
    case Op::VarX:
    case Op::VarY:
    case Op::VarZ:
    case Op::LodDepth: return NAN; // leaves: supplied by the caller
    case Op::Neg: return -a;
    case Op::Add: return a + b;
    case Op::Sub: return a - b;
    case Op::Mul: return a * b;
    case Op::Div: return a / b;
    case Op::Square: return a * a;
    case Op::PowI: return powi(a, n.iarg);
    case Op::Pow: return std::pow((a < 0 && std::floor(b) != b) ? 0.0 : a, b);
    case Op::Sqrt: return a < 0 ? 0.0 : std::sqrt(a);
    case Op::Exp: return std::exp(a);
    case Op::Log: return log_clamped(a);
    case Op::Sin: return std::sin(a);
    case Op::Cos: return std::cos(a);
    case Op::Abs: return std::fabs(a);
    case Op::Min: return (b < a || std::isnan(a)) ? b : a;
    case Op::Max: return (b > a || std::isnan(a)) ? b : a;
    case Op::Floor: return std::floor(a);
    case Op::Fract: return a - std::floor(a);
    case Op::Lt: return a < b;
    case Op::Le: return a <= b;
    case Op::Gt: return a > b;
    case Op::Ge: return a >= b;
    case Op::Eq: return a == b;
    case Op::Ne: return a != b;
    case Op::And: return (a != 0 && b != 0);
    case Op::Or: return (a != 0 || b != 0);
    case Op::Not: return a == 0;
    case Op::Select: return a != 0 ? b : c;
    case Op::Perlin:
    case Op::Sparse:
    case Op::Worley:
    case Op::Fractal:
    case Op::FractalLod: {
        double p[3] = {a, b, c};
        return noise_op(n, p, nullptr, d);
    }
    }
    return NAN;
}

// The value of an op whose arguments are all constants, as constant folding and constant evaluation
// compute it: point_op, except for the language rule that pow with a constant integer exponent is
// binary powering (passes/simplify.cpp rewrites the non-constant cases to powi).
inline double fold_op(const Node& n, double a, double b, double c, double d = 0) {
    if (n.op == Op::Pow && b == std::floor(b) && std::fabs(b) <= 2147483647.0) return powi(a, int(b));
    return point_op(n, a, b, c, d);
}

} // namespace isf
