// Algebraic simplification.  Guarantees: every rewrite gives the same double for every input, NaN and
// signed zero included (so x + 0 and x * 0 and x - x are left alone), except the documented language
// rule that pow with a constant integer exponent is evaluated by binary powering (powi); where the
// rAA rule of the result differs, it is at least as tight (x * x -> square).
#include "passes.hpp"
#include "rebuild.hpp"

#include <cmath>
#include <cstring>

namespace isf {

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

class Simplifier {
  public:
    explicit Simplifier(const Graph& g) : rb_(g) {}

    Graph run() {
        for (uint32_t i = 0; i < rb_.src.size(); i++) rb_.map[i] = simplify(rb_.translated(rb_.src.nodes[i]));
        return rb_.finish();
    }

  private:
    Rebuilder rb_;

    const Node& at(uint32_t id) const { return rb_.out(id); }
    bool is_const(uint32_t id, double v) const { return at(id).op == Op::Const && same_bits(at(id).value, v); }
    bool is_const(uint32_t id) const { return at(id).op == Op::Const; }
    uint32_t add(Node n) { return rb_.add(n); }
    uint32_t make(Op op, uint32_t a, uint32_t b = 0, uint32_t c = 0, int32_t iarg = 0) {
        return simplify(Node{op, iarg, a, b, c, 0});
    }
    uint32_t konst(double v) { return add(Node{Op::Const, 0, 0, 0, 0, v}); }

    // Returns the new id computing n (whose arguments are already new ids).
    uint32_t simplify(const Node& n) {
        switch (n.op) {
        case Op::Add:
            if (is_const(n.b, -0.0)) return n.a; // x + (-0) = x, for x = -0 too
            if (is_const(n.a, -0.0)) return n.b;
            if (at(n.b).op == Op::Neg) return make(Op::Sub, n.a, at(n.b).a);
            if (at(n.a).op == Op::Neg) return make(Op::Sub, n.b, at(n.a).a);
            break;
        case Op::Sub:
            if (is_const(n.b, 0.0)) return n.a; // x - (+0) = x
            if (at(n.b).op == Op::Neg) return make(Op::Add, n.a, at(n.b).a);
            break;
        case Op::Mul:
            if (is_const(n.b, 1.0)) return n.a;
            if (is_const(n.a, 1.0)) return n.b;
            if (is_const(n.b, -1.0)) return make(Op::Neg, n.a);
            if (is_const(n.a, -1.0)) return make(Op::Neg, n.b);
            if (n.a == n.b) return make(Op::Square, n.a);
            if (at(n.a).op == Op::Neg && at(n.b).op == Op::Neg) return make(Op::Mul, at(n.a).a, at(n.b).a);
            break;
        case Op::Div:
            if (is_const(n.b, 1.0)) return n.a;
            if (is_const(n.b, -1.0)) return make(Op::Neg, n.a);
            if (is_const(n.b)) {
                // x / 2^k = x * 2^-k exactly, when 2^-k is a normal double
                double c = at(n.b).value;
                int e;
                double m = std::frexp(c, &e);
                double r = 1.0 / c;
                if (std::isfinite(c) && (m == 0.5 || m == -0.5) && std::isnormal(r)) return make(Op::Mul, n.a, konst(r));
            }
            break;
        case Op::Neg:
            if (at(n.a).op == Op::Neg) return at(n.a).a;
            break;
        case Op::Pow:
            if (is_const(n.b)) {
                double y = at(n.b).value;
                if (y == std::floor(y) && std::fabs(y) <= 2147483647.0) return make(Op::PowI, n.a, 0, 0, int32_t(y));
            }
            break;
        case Op::PowI:
            if (n.iarg == 0) return konst(1.0);
            if (n.iarg == 1) return n.a;                   // 1 * x
            if (n.iarg == 2) return make(Op::Square, n.a); // 1 * (x * x)
            if (n.iarg == -1) return make(Op::Div, konst(1.0), n.a);
            break;
        case Op::Abs:
            if (at(n.a).op == Op::Abs || at(n.a).op == Op::Square) return n.a;
            if (at(n.a).op == Op::Neg) return make(Op::Abs, at(n.a).a);
            break;
        case Op::Min:
        case Op::Max:
        case Op::And:
        case Op::Or:
            if (n.a == n.b) return n.a;
            break;
        case Op::Select:
            if (n.b == n.c) return n.b;
            if (at(n.a).op == Op::Not) return make(Op::Select, at(n.a).a, n.c, n.b);
            break;
        case Op::Not:
            if (at(n.a).op == Op::Not) return at(n.a).a;
            break;
        case Op::Gt: return make(Op::Lt, n.b, n.a); // a > b is b < a, NaN included
        case Op::Ge: return make(Op::Le, n.b, n.a);
        case Op::Const:
        case Op::BConst:
        case Op::Param:
        case Op::LodDepth:
        case Op::VarX:
        case Op::VarY:
        case Op::VarZ:
        case Op::Square:
        case Op::Sqrt:
        case Op::Exp:
        case Op::Log:
        case Op::Sin:
        case Op::Cos:
        case Op::Floor:
        case Op::Fract:
        case Op::Lt:
        case Op::Le:
        case Op::Eq:
        case Op::Ne:
        case Op::Perlin:
        case Op::Sparse:
        case Op::Worley:
        case Op::Fractal:
        case Op::FractalLod: break;
        }
        return add(n);
    }
};

} // namespace

Graph simplify(const Graph& g) { return Simplifier(g).run(); }

} // namespace isf
