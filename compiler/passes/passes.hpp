// Graph passes, one per file.  Each takes a graph and returns one that computes the same outputs with
// the same point and rAA semantics (rewrites are exact in IEEE arithmetic, NaN and signed zero
// included; where a rewrite changes an rAA result it only makes it tighter and stays sound).
#pragma once
#include "compiler/graph.hpp"

namespace isf {

// Folds every op whose arguments are all constants (point semantics), and conditions on constant
// booleans.  Params are never folded.  (fold.cpp)
Graph fold_constants(const Graph& g);

// Algebraic simplification with IEEE-exact rules only (x*1, x-0, --x, x*x -> square, pow with a
// constant integer exponent -> powi, ...).  (simplify.cpp)
Graph simplify(const Graph& g);

// Common-subexpression elimination by hash-consing (commutative ops are keyed by sorted operands).
// (cse.cpp)
Graph eliminate_common_subexpressions(const Graph& g);

// Removes every node that no output reaches; keeps the order.  (dce.cpp)
Graph eliminate_dead_code(const Graph& g);

// The level of detail's inputs: every fractal sum whose coordinates are affine in p becomes a
// FractalLod with its footprint, from four params after the surface's own (Graph::lod_params; 0 by
// default: the same doubles).  (lod.cpp)
Graph add_level_of_detail(const Graph& g);

// Rebuilds chains of min (or max) whose inner links have no other use as balanced trees over the same
// operands in the same order (exact, NaN and signed zero included).  (balance.cpp)
Graph balance_minmax(const Graph& g);

} // namespace isf
