// Constant folding.  Guarantees: an op whose arguments are all Const (BConst for conditions) is
// replaced by its value under the point semantics (point_ops.hpp), which the rAA kernel then holds
// exactly; a Select on a constant condition becomes the chosen branch; and/or with one constant side
// reduce.  Params, the point and everything that depends on them are left alone.
#include "passes.hpp"
#include "rebuild.hpp"

#include "compiler/point_ops.hpp"


namespace isf {

Graph fold_constants(const Graph& g) {
    Rebuilder rb(g);
    auto is_const = [&](uint32_t id) { return rb.out(id).op == Op::Const || rb.out(id).op == Op::BConst; };
    for (uint32_t i = 0; i < g.size(); i++) {
        Node n = rb.translated(g.nodes[i]);
        int ar = op_arity(n.op);
        bool all_const = ar > 0;
        for (int k = 0; k < ar; k++) all_const &= is_const(arg(n, k));
        if (all_const) {
            double a = rb.out(n.a).value, b = ar > 1 ? rb.out(n.b).value : 0, c = ar > 2 ? rb.out(n.c).value : 0,
                   d = ar > 3 ? rb.out(n.d).value : 0;
            double v = fold_op(n, a, b, c, d);
            rb.map[i] = rb.add({op_is_bool(n.op) ? Op::BConst : Op::Const, 0, 0, 0, 0, v});
            continue;
        }
        if (n.op == Op::Select && rb.out(n.a).op == Op::BConst) {
            rb.map[i] = rb.out(n.a).value != 0 ? n.b : n.c;
            continue;
        }
        if ((n.op == Op::And || n.op == Op::Or) && (is_const(n.a) || is_const(n.b))) {
            uint32_t k = is_const(n.a) ? n.a : n.b, other = is_const(n.a) ? n.b : n.a;
            bool kv = rb.out(k).value != 0;
            // and(false, x) = false, and(true, x) = x; or(true, x) = true, or(false, x) = x
            if (n.op == Op::And) rb.map[i] = kv ? other : k;
            else rb.map[i] = kv ? k : other;
            continue;
        }
        rb.map[i] = rb.add(n);
    }
    return rb.finish();
}

} // namespace isf
