#include "graph.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace isf {

int op_arity(Op op) {
    switch (op) {
#define X(name, arity, mnem, res, raa)                                                                      \
    case Op::name:                                                                                     \
        return arity;
#include "ops.def"
#undef X
    }
    return 0;
}

const char* op_name(Op op) {
    switch (op) {
#define X(name, arity, mnem, res, raa)                                                                      \
    case Op::name:                                                                                     \
        return mnem;
#include "ops.def"
#undef X
    }
    return "?";
}

bool op_is_bool(Op op) {
    constexpr bool S = false, B = true;
    (void)S, (void)B;
    switch (op) {
#define X(name, arity, mnem, res, raa)                                                                      \
    case Op::name:                                                                                     \
        return res;
#include "ops.def"
#undef X
    }
    return false;
}

const char* op_raa_symbol(Op op) {
    switch (op) {
#define X(name, arity, mnem, res, raa)                                                                      \
    case Op::name:                                                                                     \
        return arity == 0 ? nullptr : "isf_raa_" #raa;
#include "ops.def"
#undef X
    }
    return nullptr;
}

bool op_arg_is_bool(Op op, int arg) {
    switch (op) {
    case Op::And:
    case Op::Or:
    case Op::Not: return true;
    case Op::Select: return arg == 0;
    default: return false;
    }
}

bool Node::operator==(const Node& o) const {
    // Constants compare by bit pattern, so that -0 and +0 (and NaN payloads) stay distinct.
    return op == o.op && iarg == o.iarg && a == o.a && b == o.b && c == o.c && d == o.d && kind == o.kind && count == o.count &&
           std::memcmp(&value, &o.value, sizeof value) == 0 && std::memcmp(&value2, &o.value2, sizeof value2) == 0;
}

std::string Graph::verify() const {
    for (uint32_t i = 0; i < nodes.size(); i++) {
        const Node& n = nodes[i];
        int ar = op_arity(n.op);
        for (int k = 0; k < ar; k++) {
            uint32_t a = arg(n, k);
            if (a >= i) return "node %" + std::to_string(i) + " uses %" + std::to_string(a) + " out of order";
            if (op_is_bool(nodes[a].op) != op_arg_is_bool(n.op, k))
                return "node %" + std::to_string(i) + ": argument " + std::to_string(k) + " has the wrong type";
        }
        if (n.op == Op::LodDepth && (n.iarg < 0 || size_t(n.iarg) + 4 > kernel_params() || n.d > params.size()))
            return "node %" + std::to_string(i) + ": the level of detail's params out of range";
        if (n.op == Op::Param && (n.iarg < 0 || size_t(n.iarg) >= kernel_params()))
            return "node %" + std::to_string(i) + ": param index out of range";
    }
    for (uint32_t o : outputs)
        if (o >= nodes.size()) return "output out of range";
    return "";
}

static std::string fmt_double(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    // shortest round-trip form
    for (int prec = 1; prec <= 17; prec++) {
        char b2[64];
        std::snprintf(b2, sizeof b2, "%.*g", prec, v);
        if (std::strtod(b2, nullptr) == v || std::isnan(v)) return b2;
    }
    return buf;
}

std::string print_graph(const Graph& g) {
    std::string out;
    for (uint32_t i = 0; i < g.nodes.size(); i++) {
        const Node& n = g.nodes[i];
        out += "%" + std::to_string(i) + " = " + op_name(n.op);
        switch (n.op) {
        case Op::Const:
        case Op::BConst: out += " " + fmt_double(n.value); break;
        case Op::Param:
            out += " " + (size_t(n.iarg) < g.params.size() ? g.params[n.iarg].name
                          : size_t(n.iarg) < g.kernel_params() ? "lod." + std::to_string(n.iarg - g.params.size())
                                                               : std::string("?")) +
                   " #" +
                   std::to_string(n.iarg);
            break;
        case Op::PowI: out += " %" + std::to_string(n.a) + ", " + std::to_string(n.iarg); break;
        case Op::LodDepth:
            out += " #" + std::to_string(n.iarg) + " stretch " + fmt_double(n.value) +
                   (n.d ? " * |" + g.params[n.d - 1].name + "|" : std::string());
            break;
        case Op::Perlin:
        case Op::Sparse:
        case Op::Worley:
        case Op::Fractal:
        case Op::FractalLod: {
            out += " %" + std::to_string(n.a) + ", %" + std::to_string(n.b) + ", %" + std::to_string(n.c);
            if (n.op == Op::FractalLod) out += ", %" + std::to_string(n.d);
            if (n.op == Op::Worley) out += n.kind == 0 ? " F1" : n.kind == 1 ? " F2" : " F2-F1";
            if (n.op == Op::Fractal || n.op == Op::FractalLod)
                out += std::string(n.kind == 0 ? " fbm" : n.kind == 1 ? " turbulence" : " ridged") + " octaves " +
                       std::to_string(n.count) + " lacunarity " + fmt_double(n.value) + " gain " + fmt_double(n.value2);
            out += " seed " + std::to_string(n.iarg);
            break;
        }
        default:
            for (int k = 0; k < op_arity(n.op); k++) out += (k ? ", %" : " %") + std::to_string(arg(n, k));
        }
        out += "\n";
    }
    for (size_t k = 0; k < g.outputs.size(); k++)
        out += "output " + (k < g.output_names.size() ? g.output_names[k] : std::to_string(k)) + " = %" +
               std::to_string(g.outputs[k]) + "\n";
    return out;
}

std::vector<uint8_t> gradient_deps(const Graph& g) {
    std::vector<uint8_t> d(g.nodes.size(), 0);
    for (uint32_t i = 0; i < g.nodes.size(); i++) {
        const Node& n = g.nodes[i];
        switch (n.op) {
        case Op::VarX: d[i] = 1; break;
        case Op::VarY: d[i] = 2; break;
        case Op::VarZ: d[i] = 4; break;
        case Op::Select: d[i] = d[n.b] | d[n.c]; break; // the condition has no gradient
        case Op::Floor: d[i] = 0; break;                 // piecewise constant
        case Op::PowI: d[i] = n.iarg == 0 ? 0 : d[n.a]; break;
        case Op::FractalLod: d[i] = d[n.a] | d[n.b] | d[n.c]; break; // the cut is piecewise constant
        default:
            if (op_is_bool(n.op)) break;                  // conditions have no gradient
            for (int k = 0; k < op_arity(n.op); k++) d[i] |= d[arg(n, k)];
        }
    }
    return d;
}

} // namespace isf
