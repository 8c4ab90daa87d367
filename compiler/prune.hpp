// The choices of a graph (its min, max and select nodes) and what the specialised kernels need of its
// shape: per node its arguments, per choice the operand each decision keeps, and which nodes some
// decision can leave uncomputed ("prunable": every path from the output to them passes an operand of a
// choice).  Nodes that are not prunable are computed under every specialisation, so the specialised
// kernels test liveness only on the others (runtime/include/isf/kernel.h, docs/renderer.md "Pruning").
#pragma once
#include "graph.hpp"

#include "isf/kernel.h"

#include <vector>

namespace isf {

inline bool op_is_choice(Op op) { return op == Op::Min || op == Op::Max || op == Op::Select; }

struct PruneTable {
    std::vector<uint32_t> args;      // ISF_NODE_ARGS per node, ISF_NO_ARG where the node has fewer
    std::vector<isf_choice> choices; // in node order
    std::vector<int32_t> choice_of;  // per node: its index in choices, or -1
    std::vector<uint8_t> prunable;   // per node: some specialisation may leave it uncomputed
    // Per prunable node: the node whose live bit it shares (itself, or for a node whose one user is
    // not a choice, that user's guard: the one is computed exactly when the other is).  The kernels
    // test one bit for a run of consecutive nodes with the same guard.
    std::vector<uint32_t> guard;
    // The segments: maximal runs of consecutive nodes with the same guard (ISF_NO_ARG for nodes that
    // are not prunable), the first node of each and its guard.  A specialisation's segments are those
    // whose guard is live, in order (isf_spec.segs): the one-cell rAA kernel computes just those.
    std::vector<uint32_t> seg_start, seg_guard;
    uint32_t output = 0;

    bool empty() const { return choices.empty(); }
    // A view for the runtime (valid while the table lives).
    isf_prune_info info() const {
        return isf_prune_info{uint32_t(choice_of.size()), output,      uint32_t(choices.size()), args.data(),
                              choices.data(),           uint32_t(seg_guard.size()), seg_guard.data(),
                              seg_start.data()};
    }
};

PruneTable prune_table(const Graph& g);

} // namespace isf
