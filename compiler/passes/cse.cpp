// Common-subexpression elimination.  Guarantees: no two nodes of the result are equal (same op,
// immediate and arguments; constants compared by bit pattern, so -0 and +0 stay apart); commutative
// ops whose IEEE result does not depend on operand order (add, mul, eq, ne, and, or) are keyed by
// sorted operands.  min and max are not treated as commutative: min(+0, -0) and min(-0, +0) differ.
#include "passes.hpp"
#include "rebuild.hpp"

#include <cstring>
#include <unordered_map>

namespace isf {

namespace {

bool commutative(Op op) {
    switch (op) {
    case Op::Add:
    case Op::Mul:
    case Op::Eq:
    case Op::Ne:
    case Op::And:
    case Op::Or: return true;
    default: return false;
    }
}

struct NodeHash {
    size_t operator()(const Node& n) const {
        uint64_t bits;
        std::memcpy(&bits, &n.value, sizeof bits);
        uint64_t h = uint64_t(n.op) * 0x9E3779B97F4A7C15ull;
        h ^= (uint64_t(uint32_t(n.iarg)) + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2));
        h ^= (uint64_t(n.a) * 0xBF58476D1CE4E5B9ull) + (h << 6) + (h >> 2);
        h ^= (uint64_t(n.b) * 0x94D049BB133111EBull) + (h << 6) + (h >> 2);
        h ^= (uint64_t(n.c) * 0xD6E8FEB86659FD93ull) + (h << 6) + (h >> 2);
        h ^= (uint64_t(n.d) * 0x9E3779B97F4A7C15ull) + (h << 6) + (h >> 2);
        h ^= bits + (h << 6) + (h >> 2);
        std::memcpy(&bits, &n.value2, sizeof bits);
        h ^= bits + (uint64_t(n.kind) << 8 | n.count) + (h << 6) + (h >> 2);
        return size_t(h);
    }
};

} // namespace

Graph eliminate_common_subexpressions(const Graph& g) {
    Rebuilder rb(g);
    std::unordered_map<Node, uint32_t, NodeHash> seen;
    seen.reserve(g.size());
    for (uint32_t i = 0; i < g.size(); i++) {
        Node n = rb.translated(g.nodes[i]);
        if (commutative(n.op) && n.b < n.a) std::swap(n.a, n.b);
        auto [it, fresh] = seen.emplace(n, 0);
        if (fresh) it->second = rb.add(n);
        rb.map[i] = it->second;
    }
    return rb.finish();
}

} // namespace isf
