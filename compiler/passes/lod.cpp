// The level of detail's inputs (docs/renderer.md, "Level of detail"): every fractal sum whose
// coordinates are affine in the point p becomes a FractalLod whose fourth argument is its footprint in
// the noise's own units,
//     F = s * (g . p - c),
// g . p - c being the leaf LodDepth (one rule, not six: the level of detail costs little where it is
// off), g and c the four params after the surface's own (Graph::lod_params; the renderer sets them so
// that g . p - c is E pixel footprints at p's depth, or leaves them 0: then F = 0 and the sum is the
// plain one, bit for bit), and s the stretch of the coordinates: the largest length of the gradients of
// the three (for p * k, or a rotation of it, that is |k|; the noise's wavelength 1 is 1 / s in world
// units).  Coordinates that are not affine in p (a warped domain) keep the plain sum: no wavelength is
// known for them.  The coefficients may depend on params (fbm(p * frequency)): they are graph nodes,
// folded where constant.
#include "passes.hpp"
#include "rebuild.hpp"

#include "compiler/point_ops.hpp"

#include <array>

namespace isf {

namespace {

constexpr uint32_t kZero = 0xFFFFFFFFu; // a coefficient known to be 0

struct Lod {
    Rebuilder rb;
    std::vector<uint8_t> dep;                  // per new node: depends on p
    std::vector<uint8_t> state;                // 0 not yet known, 1 affine, 2 not affine
    std::vector<std::array<uint32_t, 3>> coef; // affine: d node / d (x, y, z)
    // per new node, whether it is a constant times at most one param, found as nodes are added (their
    // arguments are known by then: no walk, however deep the graph)
    struct Mono {
        bool ok;
        double c;  // the constant, as folding computes it
        int param; // the param, or -1
    };
    std::vector<Mono> mono;
    uint32_t one = kZero;

    explicit Lod(const Graph& g) : rb(g) {}

    const Node& at(uint32_t id) const { return rb.dst.nodes[id]; }
    uint32_t add(const Node& n) {
        uint32_t id = rb.add(n);
        bool d = n.op == Op::VarX || n.op == Op::VarY || n.op == Op::VarZ;
        for (int k = 0; k < op_arity(n.op); k++) d |= dep[arg(n, k)] != 0;
        dep.push_back(d);
        state.push_back(0);
        coef.push_back({kZero, kZero, kZero});
        mono.push_back(monomial_of(n));
        return id;
    }
    Mono monomial_of(const Node& n) const {
        const Mono no{false, 0, -1};
        if (n.op == Op::Const) return {true, n.value, -1};
        if (n.op == Op::Param) return {true, 1, n.iarg};
        int ar = op_arity(n.op);
        if (ar == 0 || ar > 3 || op_is_bool(n.op)) return no;
        Mono m[3] = {no, no, no};
        bool constants = true;
        for (int k = 0; k < ar; k++) {
            m[k] = mono[arg(n, k)];
            if (!m[k].ok) return no;
            constants &= m[k].param < 0;
        }
        if (constants) return {true, fold_op(n, m[0].c, m[1].c, m[2].c), -1}; // (a constant of constants)
        switch (n.op) {
        case Op::Neg: return {true, -m[0].c, m[0].param};
        case Op::Mul:
            if (m[0].param >= 0 && m[1].param >= 0) return no;
            return {true, m[0].c * m[1].c, m[0].param >= 0 ? m[0].param : m[1].param};
        case Op::Div: // by a constant only
            if (m[1].param >= 0) return no;
            return {true, m[0].c / m[1].c, m[0].param};
        default: return no;
        }
    }
    uint32_t node(Op op, uint32_t a, uint32_t b = 0) { return add(Node{op, 0, a, b, 0}); }
    uint32_t konst(double v) { return add(Node{Op::Const, 0, 0, 0, 0, v}); }
    uint32_t mul(uint32_t x, uint32_t y) { return x == kZero || y == kZero ? kZero : node(Op::Mul, x, y); }
    uint32_t sum(uint32_t x, uint32_t y) { return x == kZero ? y : y == kZero ? x : node(Op::Add, x, y); }
    uint32_t diff(uint32_t x, uint32_t y) { return y == kZero ? x : x == kZero ? node(Op::Neg, y) : node(Op::Sub, x, y); }
    uint32_t quot(uint32_t x, uint32_t y) { return x == kZero ? kZero : node(Op::Div, x, y); }

    // Whether new node r is a constant times at most one param (p * frequency: its coefficients are
    // frequency, or 1 * frequency): *c the constant (as folding computes it), *param the param or -1.
    bool monomial(uint32_t r, double& c, int& param) const {
        if (!mono[r].ok) return false;
        c = mono[r].c, param = mono[r].param;
        return true;
    }

    // Whether new node r is affine in p, its coefficients in coef[r]: iteratively, arguments first.
    bool affine(uint32_t r) {
        std::vector<uint32_t> stack{r};
        while (!stack.empty()) {
            uint32_t i = stack.back();
            if (state[i]) {
                stack.pop_back();
                continue;
            }
            const Node n = at(i);
            if (!dep[i]) { // a constant of p: coefficients 0
                state[i] = 1;
                stack.pop_back();
                continue;
            }
            bool linear = n.op == Op::Neg || n.op == Op::Add || n.op == Op::Sub ||
                          (n.op == Op::Mul && !(dep[n.a] && dep[n.b])) || (n.op == Op::Div && !dep[n.b]);
            if (n.op == Op::VarX || n.op == Op::VarY || n.op == Op::VarZ) {
                if (one == kZero) one = konst(1.0);
                std::array<uint32_t, 3> c{kZero, kZero, kZero};
                c[int(n.op) - int(Op::VarX)] = one;
                coef[i] = c;
                state[i] = 1;
                stack.pop_back();
                continue;
            }
            if (!linear) {
                state[i] = 2;
                stack.pop_back();
                continue;
            }
            bool ready = true;
            for (int k = 0; k < op_arity(n.op); k++)
                if (!state[arg(n, k)]) stack.push_back(arg(n, k)), ready = false;
            if (!ready) continue;
            stack.pop_back();
            bool ok = true;
            for (int k = 0; k < op_arity(n.op); k++) ok &= state[arg(n, k)] == 1;
            if (!ok) {
                state[i] = 2;
                continue;
            }
            std::array<uint32_t, 3> c{};
            for (int j = 0; j < 3; j++) {
                uint32_t ca = coef[n.a][j], cb = op_arity(n.op) > 1 ? coef[n.b][j] : kZero;
                switch (n.op) {
                case Op::Neg: c[j] = ca == kZero ? kZero : node(Op::Neg, ca); break;
                case Op::Add: c[j] = sum(ca, cb); break;
                case Op::Sub: c[j] = diff(ca, cb); break;
                case Op::Mul: c[j] = dep[n.a] ? mul(ca, n.b) : mul(n.a, cb); break;
                default: c[j] = quot(ca, n.b); break; // Div by a constant of p
                }
            }
            coef[i] = c;
            state[i] = 1;
        }
        return state[r] == 1;
    }
};

} // namespace

Graph add_level_of_detail(const Graph& g) {
    bool any = false;
    for (const Node& n : g.nodes) any |= n.op == Op::Fractal;
    if (!any || g.lod_params) return g;
    Lod l(g);
    l.rb.dst.lod_params = 4;
    uint32_t base = uint32_t(g.params.size()), depth = kZero;
    for (uint32_t i = 0; i < g.size(); i++) {
        Node n = l.rb.translated(g.nodes[i]);
        if (n.op != Op::Fractal || !(l.affine(n.a) && l.affine(n.b) && l.affine(n.c))) {
            l.rb.map[i] = l.add(n);
            continue;
        }
        // s: the largest length of the three coordinates' gradients.  Where every coefficient is a
        // constant times one and the same param k (or a constant), s = (the constants' s) * |k|: the
        // leaf computes it.  Otherwise s is a graph expression.
        bool known = true, any_row = false;
        int stretch_param = -1, with_param = 0, without = 0;
        double sv = 0;
        for (uint32_t q : {n.a, n.b, n.c}) {
            bool row = false;
            double sq = 0, c = 0;
            for (uint32_t cn : l.coef[q]) {
                if (cn == kZero) continue;
                int pk = -1; // (a coefficient that is no monomial: no param, 0; the stretch is then a graph expression)
                if (!l.monomial(cn, c, pk)) c = 0, pk = -1, known = false;
                if (pk >= 0 && stretch_param >= 0 && pk != stretch_param) known = false;
                if (pk >= 0) stretch_param = pk;
                (pk >= 0 ? with_param : without)++;
                sq = row ? sq + c * c : c * c;
                row = true;
            }
            if (!row) continue;
            double len = point_op(Node{Op::Sqrt}, sq, 0, 0);
            sv = any_row ? point_op(Node{Op::Max}, sv, len, 0) : len;
            any_row = true;
        }
        if (with_param && without) known = false; // (a row of k x and y: no common factor)
        if (!any_row) { // the same point everywhere: nothing to cut
            l.rb.map[i] = l.add(n);
            continue;
        }
        n.op = Op::FractalLod;
        if (known) { // F = LodDepth with the stretch: one rule
            Node leaf{Op::LodDepth, int32_t(base), 0, 0, 0, sv};
            leaf.d = uint32_t(stretch_param + 1);
            n.d = l.add(leaf);
        } else { // a stretch of params: s * LodDepth(1), s a graph expression
            uint32_t s = kZero;
            for (uint32_t q : {n.a, n.b, n.c}) {
                uint32_t sq = kZero;
                for (uint32_t c : l.coef[q]) sq = l.sum(sq, c == kZero ? kZero : l.node(Op::Square, c));
                if (sq == kZero) continue;
                uint32_t len = l.node(Op::Sqrt, sq);
                s = s == kZero ? len : l.node(Op::Max, s, len);
            }
            if (depth == kZero) depth = l.add(Node{Op::LodDepth, int32_t(base), 0, 0, 0, 1.0}); // shared by every sum
            n.d = l.node(Op::Mul, s, depth);
        }
        l.rb.map[i] = l.add(n);
    }
    return l.rb.finish();
}

} // namespace isf
