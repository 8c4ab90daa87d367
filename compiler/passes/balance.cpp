// Balancing of min and max chains.  A union of n parts written left to right is a chain
// min(min(min(a, b), c), ...) of depth n - 1; this pass rebuilds every such chain (its inner links used
// only by the chain) as a balanced tree over the same operands in the same order, of depth
// ceil(log2 n).  Exact: the point kernel's min(a, b) is a unless b < a (or a is NaN), so a chain and a
// tree both give the leftmost of the smallest non-NaN operands (NaN when all are), the same double and
// the same gradient; max likewise.  What it is for: pruning (docs/renderer.md).  A cell near one part
// decides the links above it, and in a tree they are log2 n of them instead of up to n.
#include "passes.hpp"
#include "rebuild.hpp"

namespace isf {

namespace {
bool is_minmax(Op op) { return op == Op::Min || op == Op::Max; }
} // namespace

Graph balance_minmax(const Graph& g) {
    size_t n = g.size();
    std::vector<uint32_t> uses(n, 0);
    for (const Node& nd : g.nodes)
        for (int k = 0; k < op_arity(nd.op); k++) uses[arg(nd, k)]++;
    for (uint32_t o : g.outputs) uses[o] += 2; // (an output is never an inner link)
    // inner[i]: a link of the chain of its one user, of the same op
    std::vector<char> inner(n, 0);
    for (uint32_t i = 0; i < n; i++) {
        const Node& nd = g.nodes[i];
        if (!is_minmax(nd.op)) continue;
        for (uint32_t a : {nd.a, nd.b})
            if (g.nodes[a].op == nd.op && uses[a] == 1) inner[a] = 1;
    }
    Rebuilder rb(g);
    std::vector<uint32_t> leaves, stack;
    for (uint32_t i = 0; i < n; i++) {
        const Node& nd = g.nodes[i];
        if (inner[i]) continue; // built with its chain's root
        if (!is_minmax(nd.op) || (!inner[nd.a] && !inner[nd.b])) {
            rb.map[i] = rb.add(rb.translated(nd));
            continue;
        }
        // the chain's operands, left to right
        leaves.clear();
        stack.assign({nd.b, nd.a});
        while (!stack.empty()) {
            uint32_t x = stack.back();
            stack.pop_back();
            if (inner[x]) {
                stack.push_back(g.nodes[x].b);
                stack.push_back(g.nodes[x].a);
            } else {
                leaves.push_back(rb.map[x]);
            }
        }
        // a balanced tree over them, the left half first
        std::vector<uint32_t> level = leaves;
        while (level.size() > 1) {
            std::vector<uint32_t> next;
            for (size_t k = 0; k + 1 < level.size(); k += 2) {
                Node t{nd.op};
                t.a = level[k];
                t.b = level[k + 1];
                next.push_back(rb.add(t));
            }
            if (level.size() % 2) next.push_back(level.back());
            level.swap(next);
        }
        rb.map[i] = level[0];
    }
    return rb.finish();
}

} // namespace isf
