// How a node is evaluated in rAA: the generic rule of ops.def, or a specialisation for a constant
// operand (cheaper, and exact in the constant).  Shared by the interpreter and the code generator so
// both run the same rules.
#pragma once
#include "graph.hpp"

namespace isf {

enum class RaaForm {
    Generic, // isf_raa_<op>(z, args...)
    ScaleB,  // mul by the constant b: isf_raa_scale(z, a, b.value)
    ScaleA,  // mul by the constant a: isf_raa_scale(z, b, a.value)
    DivC,    // div by the constant b: isf_raa_divc(z, a, b.value)
    ScaleParamB, // mul by the parameter b: isf_raa_scale(z, a, params[b.iarg]) (a parameter is exact)
    ScaleParamA, // mul by the parameter a: isf_raa_scale(z, b, params[a.iarg])
};

inline RaaForm raa_form(const Graph& g, const Node& n) {
    if (n.op == Op::Mul) {
        if (g.nodes[n.b].op == Op::Const) return RaaForm::ScaleB;
        if (g.nodes[n.a].op == Op::Const) return RaaForm::ScaleA;
        if (g.nodes[n.b].op == Op::Param) return RaaForm::ScaleParamB;
        if (g.nodes[n.a].op == Op::Param) return RaaForm::ScaleParamA;
    }
    if (n.op == Op::Div && g.nodes[n.b].op == Op::Const) return RaaForm::DivC;
    return RaaForm::Generic;
}

} // namespace isf
