// Dead-code elimination.  Guarantees: the result holds exactly the nodes some output reaches, in the
// same relative order (so it stays topologically ordered); params stay (they are kernel arguments
// even when unused).  This is what makes "only what the surface reaches is compiled" hold.
#include "passes.hpp"
#include "rebuild.hpp"

namespace isf {

Graph eliminate_dead_code(const Graph& g) {
    std::vector<char> live(g.size(), 0);
    for (uint32_t o : g.outputs) live[o] = 1;
    for (uint32_t i = uint32_t(g.size()); i-- > 0;) {
        if (!live[i]) continue;
        const Node& n = g.nodes[i];
        for (int k = 0; k < op_arity(n.op); k++) live[arg(n, k)] = 1;
    }
    Rebuilder rb(g);
    for (uint32_t i = 0; i < g.size(); i++)
        if (live[i]) rb.map[i] = rb.add(rb.translated(g.nodes[i]));
    return rb.finish();
}

} // namespace isf
