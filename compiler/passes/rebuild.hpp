// Shared by the passes: rebuilds a graph node by node, mapping old ids to new ones.
#pragma once
#include "compiler/graph.hpp"

namespace isf {

struct Rebuilder {
    const Graph& src;
    Graph dst;
    std::vector<uint32_t> map; // old id -> new id

    explicit Rebuilder(const Graph& g) : src(g), map(g.size(), 0) {
        dst.params = g.params;
        dst.output_names = g.output_names;
        dst.lod_params = g.lod_params;
    }
    // n with its arguments translated to new ids
    Node translated(const Node& n) const {
        Node t = n;
        int ar = op_arity(n.op);
        if (ar > 0) t.a = map[n.a];
        if (ar > 1) t.b = map[n.b];
        if (ar > 2) t.c = map[n.c];
        if (ar > 3) t.d = map[n.d];
        return t;
    }
    uint32_t add(const Node& n) { return dst.add(n); }
    const Node& out(uint32_t new_id) const { return dst.nodes[new_id]; }
    Graph finish() {
        dst.outputs.clear();
        for (uint32_t o : src.outputs) dst.outputs.push_back(map[o]);
        return std::move(dst);
    }
};

} // namespace isf
