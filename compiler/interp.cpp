#include "interp.hpp"

#include "point_ops.hpp"
#include "raa_form.hpp"

#include "isf/noise.h"

#include <cfloat>
#include <array>
#include <cmath>

namespace isf {

Interpreter::Interpreter(const Graph& g) : g_(g), deps_(gradient_deps(g)) {}

PointGrad Interpreter::point(const double p[3], const double* params, size_t output) const {
    size_t n = g_.size();
    std::vector<double> v(n);
    std::vector<std::array<double, 3>> d(n, {0, 0, 0});
    for (uint32_t i = 0; i < n; i++) {
        const Node& nd = g_.nodes[i];
        uint8_t mask = deps_[i];
        auto has = [&](uint32_t id, int k) { return (deps_[id] >> k) & 1; };
        double a = op_arity(nd.op) > 0 ? v[nd.a] : 0, b = op_arity(nd.op) > 1 ? v[nd.b] : 0,
               c = op_arity(nd.op) > 2 ? v[nd.c] : 0, dd = op_arity(nd.op) > 3 ? v[nd.d] : 0;
        double ng[3] = {0, 0, 0}; // a noise's gradient with respect to its arguments
        switch (nd.op) {
        case Op::Param: v[i] = params[nd.iarg]; break;
        case Op::VarX: v[i] = p[0]; break;
        case Op::VarY: v[i] = p[1]; break;
        case Op::VarZ: v[i] = p[2]; break;
        case Op::LodDepth: v[i] = isf_lod_depth(p, params + nd.iarg, lod_stretch(nd, params)); break;
        case Op::Perlin:
        case Op::Sparse:
        case Op::Worley:
        case Op::Fractal:
        case Op::FractalLod: {
            double q[3] = {a, b, c};
            v[i] = noise_op(nd, q, ng, dd);
            break;
        }
        default: v[i] = point_op(nd, a, b, c);
        }
        double val = v[i];
        for (int k = 0; k < 3; k++) {
            if (!((mask >> k) & 1)) continue;
            bool ha = op_arity(nd.op) > 0 && has(nd.a, k), hb = op_arity(nd.op) > 1 && has(nd.b, k),
                 hc = op_arity(nd.op) > 2 && has(nd.c, k);
            double da = ha ? d[nd.a][k] : 0.0, db = hb ? d[nd.b][k] : 0.0, dc = hc ? d[nd.c][k] : 0.0;
            double r = 0;
            switch (nd.op) {
            case Op::VarX:
            case Op::VarY:
            case Op::VarZ: r = 1.0; break;
            case Op::Neg: r = -da; break;
            case Op::Add: r = ha && hb ? da + db : ha ? da : db; break;
            case Op::Sub: r = ha && hb ? da - db : ha ? da : -db; break;
            case Op::Mul: r = ha && hb ? da * b + a * db : ha ? da * b : a * db; break;
            case Op::Div: {
                if (hb) {
                    double t = val * db;
                    r = ha ? (da - t) / b : (-t) / b;
                } else {
                    r = da / b;
                }
                break;
            }
            case Op::Square: r = (a + a) * da; break;
            case Op::PowI: r = (double(nd.iarg) * powi(a, nd.iarg - 1)) * da; break;
            case Op::Pow: {
                bool clamped = a < 0 && std::floor(b) != b;
                double base = clamped ? 0.0 : a;
                double ta = clamped ? 0.0 : (b * std::pow(base, b - 1.0)) * da;
                double tb = base > 0 ? (val * std::log(base)) * db : 0.0;
                r = ha && hb ? ta + tb : ha ? ta : tb;
                break;
            }
            case Op::Sqrt: r = a > 0 ? da * (0.5 / val) : 0.0; break;
            case Op::Exp: r = da * val; break;
            case Op::Log: r = a < DBL_MIN ? 0.0 : da / a; break;
            case Op::Sin: r = da * std::cos(a); break;
            case Op::Cos: r = da * (-std::sin(a)); break;
            case Op::Abs: r = a < 0 ? -da : da; break;
            case Op::Min: r = (b < a || std::isnan(a)) ? db : da; break;
            case Op::Max: r = (b > a || std::isnan(a)) ? db : da; break;
            case Op::Fract: r = da; break;
            case Op::Select: r = a != 0 ? db : dc; break;
            case Op::Perlin:
            case Op::Sparse:
            case Op::Worley:
            case Op::Fractal:
            case Op::FractalLod: {
                // the chain rule (not through FractalLod's footprint: the cut is piecewise constant), over the arguments present, in the order a, b, c
                bool first = true;
                const bool hs[3] = {ha, hb, hc};
                const double ds[3] = {da, db, dc};
                for (int j = 0; j < 3; j++) {
                    if (!hs[j]) continue;
                    double t = ng[j] * ds[j];
                    r = first ? t : r + t;
                    first = false;
                }
                break;
            }
            case Op::Const:
            case Op::BConst:
            case Op::Param:
            case Op::LodDepth:
            case Op::Floor:
            case Op::Lt:
            case Op::Le:
            case Op::Gt:
            case Op::Ge:
            case Op::Eq:
            case Op::Ne:
            case Op::And:
            case Op::Or:
            case Op::Not: r = 0; break;
            }
            d[i][k] = r;
        }
    }
    uint32_t o = g_.outputs[output];
    PointGrad res;
    res.value = v[o];
    for (int k = 0; k < 3; k++) res.grad[k] = ((deps_[o] >> k) & 1) ? d[o][k] : 0.0;
    return res;
}

isf_raa Interpreter::raa(const isf_raa xyz[3], const double* params, size_t output) const {
    size_t n = g_.size();
    std::vector<isf_raa> v(n);
    for (uint32_t i = 0; i < n; i++) {
        const Node& nd = g_.nodes[i];
        isf_raa* z = &v[i];
        const isf_raa* a = op_arity(nd.op) > 0 ? &v[nd.a] : nullptr;
        const isf_raa* b = op_arity(nd.op) > 1 ? &v[nd.b] : nullptr;
        const isf_raa* c = op_arity(nd.op) > 2 ? &v[nd.c] : nullptr;
        const isf_raa* d = op_arity(nd.op) > 3 ? &v[nd.d] : nullptr;
        switch (raa_form(g_, nd)) {
        case RaaForm::ScaleB: isf_raa_scale(z, a, g_.nodes[nd.b].value); continue;
        case RaaForm::ScaleA: isf_raa_scale(z, b, g_.nodes[nd.a].value); continue;
        case RaaForm::DivC: isf_raa_divc(z, a, g_.nodes[nd.b].value); continue;
        case RaaForm::ScaleParamB: isf_raa_scale(z, a, params[g_.nodes[nd.b].iarg]); continue;
        case RaaForm::ScaleParamA: isf_raa_scale(z, b, params[g_.nodes[nd.a].iarg]); continue;
        case RaaForm::Generic: break;
        }
        switch (nd.op) {
        case Op::Const: isf_raa_const(z, nd.value); break;
        case Op::BConst: *z = isf_raa{nd.value, 0, 0, 0, 0, nd.value, nd.value}; break;
        case Op::Param: isf_raa_const(z, params[nd.iarg]); break;
        case Op::VarX: isf_raa_var(z, &xyz[0]); break;
        case Op::VarY: isf_raa_var(z, &xyz[1]); break;
        case Op::VarZ: isf_raa_var(z, &xyz[2]); break;
        case Op::LodDepth: isf_raa_lod_depth(z, xyz, params + nd.iarg, lod_stretch(nd, params)); break;
        case Op::PowI: isf_raa_powi(z, a, nd.iarg); break;
        case Op::Neg: isf_raa_neg(z, a); break;
        case Op::Add: isf_raa_add(z, a, b); break;
        case Op::Sub: isf_raa_sub(z, a, b); break;
        case Op::Mul: isf_raa_mul(z, a, b); break;
        case Op::Div: isf_raa_div(z, a, b); break;
        case Op::Square: isf_raa_square(z, a); break;
        case Op::Pow: isf_raa_pow(z, a, b); break;
        case Op::Sqrt: isf_raa_sqrt(z, a); break;
        case Op::Exp: isf_raa_exp(z, a); break;
        case Op::Log: isf_raa_log(z, a); break;
        case Op::Sin: isf_raa_sin(z, a); break;
        case Op::Cos: isf_raa_cos(z, a); break;
        case Op::Abs: isf_raa_abs(z, a); break;
        case Op::Min: isf_raa_min(z, a, b); break;
        case Op::Max: isf_raa_max(z, a, b); break;
        case Op::Floor: isf_raa_floor(z, a); break;
        case Op::Fract: isf_raa_fract(z, a); break;
        case Op::Lt: isf_raa_lt(z, a, b); break;
        case Op::Le: isf_raa_le(z, a, b); break;
        case Op::Gt: isf_raa_gt(z, a, b); break;
        case Op::Ge: isf_raa_ge(z, a, b); break;
        case Op::Eq: isf_raa_eq(z, a, b); break;
        case Op::Ne: isf_raa_ne(z, a, b); break;
        case Op::And: isf_raa_and(z, a, b); break;
        case Op::Or: isf_raa_or(z, a, b); break;
        case Op::Not: isf_raa_not(z, a); break;
        case Op::Select: isf_raa_select(z, a, b, c); break;
        case Op::Perlin: isf_raa_perlin(z, a, b, c, nd.iarg); break;
        case Op::Sparse: isf_raa_sparse(z, a, b, c, nd.iarg); break;
        case Op::Worley: isf_raa_worley(z, a, b, c, nd.kind, nd.iarg); break;
        case Op::Fractal: isf_raa_fractal(z, a, b, c, nd.kind, nd.count, nd.value, nd.value2, nd.iarg); break;
        case Op::FractalLod:
            isf_raa_fractal_lod(z, a, b, c, d, nd.kind, nd.count, nd.value, nd.value2, nd.iarg);
            break;
        }
    }
    return v[g_.outputs[output]];
}

} // namespace isf
