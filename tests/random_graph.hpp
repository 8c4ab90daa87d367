// Random expression graphs and random rAA cells, for the conformance and soundness tests.
#pragma once
#include "compiler/graph.hpp"

#include "isf/raa.h"

#include <array>
#include <cmath>
#include <random>
#include <vector>

namespace isf::test {

using Rng = std::mt19937_64;

inline double uniform(Rng& r, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(r); }
inline double log_uniform(Rng& r, double lo, double hi) { return std::exp(uniform(r, std::log(lo), std::log(hi))); }
inline int uniform_int(Rng& r, int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(r); }

// A graph whose single output is a random scalar expression tree of the given depth over x, y, z,
// constants and params (nparams of them).  Every op of the table appears; conditions feed selects.
struct GraphGen {
    Rng& rng;
    Graph g;
    uint32_t vars[3];
    int nparams;
    bool steps = true; // floor and fract (piecewise constant or with jumps)

    GraphGen(Rng& r, int nparams_) : rng(r), nparams(nparams_) {
        vars[0] = g.add({Op::VarX});
        vars[1] = g.add({Op::VarY});
        vars[2] = g.add({Op::VarZ});
        for (int i = 0; i < nparams; i++) g.params.push_back({"p" + std::to_string(i), uniform(rng, -2, 2)});
    }

    uint32_t leaf() {
        int k = uniform_int(rng, 0, 9);
        if (k < 6) return vars[k % 3];
        if (k < 8 || nparams == 0) {
            static const double nice[] = {0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 3.0, -2.5, 0.1, 10.0};
            double v = uniform_int(rng, 0, 1) ? nice[uniform_int(rng, 0, 9)] : uniform(rng, -3, 3);
            return g.add({Op::Const, 0, 0, 0, 0, v});
        }
        return g.add({Op::Param, uniform_int(rng, 0, nparams - 1)});
    }

    uint32_t condition(int depth) {
        static const Op cmps[] = {Op::Lt, Op::Le, Op::Gt, Op::Ge, Op::Eq, Op::Ne};
        int k = uniform_int(rng, 0, 9);
        if (depth > 1 && k == 0) return g.add({Op::Not, 0, condition(depth - 1)});
        if (depth > 1 && k == 1) return g.add({uniform_int(rng, 0, 1) ? Op::And : Op::Or, 0, condition(depth - 1), condition(depth - 1)});
        Op op = cmps[uniform_int(rng, 0, 5)];
        uint32_t a = scalar(depth - 1), b = scalar(depth - 1);
        return g.add({op, 0, a, b});
    }

    uint32_t scalar(int depth) {
        if (depth <= 0) return leaf();
        static const Op unary[] = {Op::Neg, Op::Square, Op::Sqrt, Op::Exp, Op::Log, Op::Sin, Op::Cos,
                                   Op::Abs, Op::Floor, Op::Fract, Op::PowI};
        static const Op binary[] = {Op::Add, Op::Sub, Op::Mul, Op::Div, Op::Min, Op::Max, Op::Pow};
        int k = uniform_int(rng, 0, 19);
        if (k < 2) return leaf();
        if (k < 8) {
            Op op = unary[uniform_int(rng, 0, 10)];
            if (!steps && (op == Op::Floor || op == Op::Fract)) op = Op::Cos;
            uint32_t a = scalar(depth - 1);
            // keep exp from overflowing everywhere: scale its argument down
            if (op == Op::Exp) a = g.add({Op::Mul, 0, a, g.add({Op::Const, 0, 0, 0, 0, 0.25})});
            Node n{op, 0, a};
            if (op == Op::PowI) n.iarg = uniform_int(rng, -3, 5);
            return g.add(n);
        }
        if (k < 18) {
            Op op = binary[uniform_int(rng, 0, 6)];
            uint32_t a = scalar(depth - 1), b = scalar(depth - 1);
            // Mostly keep divisors and pow bases away from 0, so that ranges are not nearly always
            // the whole line (which would prove little); raw operands stay in a third of the cases.
            if (op == Op::Div && uniform_int(rng, 0, 2))
                b = g.add({Op::Add, 0, g.add({Op::Square, 0, b}), g.add({Op::Const, 0, 0, 0, 0, 0.5})});
            if (op == Op::Pow && uniform_int(rng, 0, 2))
                a = g.add({Op::Add, 0, g.add({Op::Abs, 0, a}), g.add({Op::Const, 0, 0, 0, 0, 0.25})});
            return g.add({op, 0, a, b});
        }
        uint32_t c = condition(depth - 1);
        uint32_t a = scalar(depth - 1), b = scalar(depth - 1);
        return g.add({Op::Select, 0, c, a, b});
    }

    Graph make(int depth) {
        g.outputs = {scalar(depth)};
        g.output_names = {"surface"};
        return g;
    }
};

// A random rAA cell: three coordinates sharing e_u, e_v, e_t, each with a private part, around a
// centre of magnitude `scale`, with a total radius per coordinate around r.
inline void random_cell(Rng& rng, double scale, double r, isf_raa xyz[3]) {
    for (int i = 0; i < 3; i++) {
        xyz[i].c = uniform(rng, -scale, scale);
        double w[4];
        double sum = 0;
        for (int k = 0; k < 4; k++) {
            w[k] = uniform_int(rng, 0, 4) == 0 ? 0.0 : uniform(rng, 0, 1);
            sum += w[k];
        }
        if (sum == 0) w[0] = sum = 1;
        xyz[i].u = (uniform_int(rng, 0, 1) ? 1 : -1) * r * w[0] / sum;
        xyz[i].v = (uniform_int(rng, 0, 1) ? 1 : -1) * r * w[1] / sum;
        xyz[i].t = (uniform_int(rng, 0, 1) ? 1 : -1) * r * w[2] / sum;
        xyz[i].k = r * w[3] / sum;
        isf_raa_make(&xyz[i], xyz[i].c, xyz[i].u, xyz[i].v, xyz[i].t, xyz[i].k); // its hull: the affine range
    }
}

// Sample s of a cell: the shared symbols e[0..2] and the private ones e[3..5], in [-1, 1].
inline void sample_point(const isf_raa xyz[3], const double e[6], double p[3]) {
    for (int i = 0; i < 3; i++) p[i] = xyz[i].c + xyz[i].u * e[0] + xyz[i].v * e[1] + xyz[i].t * e[2] + xyz[i].k * e[3 + i];
}

// The samples of a cell: its 64 corners, then `interior` random points.
inline std::vector<std::array<double, 6>> cell_samples(Rng& rng, int interior) {
    std::vector<std::array<double, 6>> s;
    for (int m = 0; m < 64; m++) {
        std::array<double, 6> e;
        for (int k = 0; k < 6; k++) e[k] = (m >> k) & 1 ? 1.0 : -1.0;
        s.push_back(e);
    }
    for (int i = 0; i < interior; i++) {
        std::array<double, 6> e;
        for (int k = 0; k < 6; k++) e[k] = uniform(rng, -1, 1);
        s.push_back(e);
    }
    return s;
}

// The cell given to the kernel: the private parts inflated by the rounding of the test's own sample
// construction (c + u*eu + v*ev + t*et + k*ek in doubles), so that every computed sample lies in it.
inline void inflate_for_samples(isf_raa xyz[3]) {
    for (int i = 0; i < 3; i++) {
        double mag = std::fabs(xyz[i].c) + std::fabs(xyz[i].u) + std::fabs(xyz[i].v) + std::fabs(xyz[i].t) + xyz[i].k;
        xyz[i].k += 8 * 0x1p-53 * mag + 1e-300;
        isf_raa_make(&xyz[i], xyz[i].c, xyz[i].u, xyz[i].v, xyz[i].t, xyz[i].k);
    }
}

} // namespace isf::test
