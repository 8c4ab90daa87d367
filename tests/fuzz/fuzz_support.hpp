// Shared by the libFuzzer targets: a reader over the fuzzer's bytes, and the conformance rules of
// tests/unit/conformance_test.cpp (the JIT and the interpreter give the same doubles: NaN matches NaN,
// +0 and -0 are told apart; an rAA top matches any top).  A mismatch prints both and aborts.
#pragma once
#include "compiler/graph.hpp"
#include "compiler/interp.hpp"
#include "compiler/jit.hpp"

#include "isf/raa.h"

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace isf::fuzz {

// Reads the input front to back; past its end every read gives 0.
struct Bytes {
    const uint8_t* p;
    size_t n;
    bool empty() const { return n == 0; }
    uint8_t u8() {
        if (!n) return 0;
        n--;
        return *p++;
    }
    uint16_t u16() { return uint16_t(u8() | (u8() << 8)); }
    double raw_double() {
        uint64_t v = 0;
        for (int i = 0; i < 8; i++) v |= uint64_t(u8()) << (8 * i);
        double d;
        std::memcpy(&d, &v, sizeof d);
        return d;
    }
    // Mostly "interesting" values (the conformance test's specials), sometimes any bit pattern,
    // sometimes a small number.
    double number() {
        static const double specials[] = {0.0,     -0.0,   1.0,   -1.0,  0.5,    -0.5,   2.0,   3.0,
                                          -2.5,    1e-310, -1e-310, DBL_MIN, 1e-20, 1e20,  1e308, -1e308,
                                          710.0,   -745.0, 1e300,  6.4e6, INFINITY, -INFINITY, NAN, 0.1,
                                          0.25,    10.0,   -3.0,   1e-9,  0.75,   -2.0,  4.0,   DBL_MAX};
        uint8_t k = u8();
        if (k < 128) return specials[k % 32];
        if (k < 192) return raw_double();
        return (int(u16()) - 32768) / 1024.0;
    }
};

inline bool same(double a, double b) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    return std::memcmp(&a, &b, sizeof a) == 0;
}
inline bool same_raa(const isf_raa& a, const isf_raa& b) {
    if (isf_raa_is_top(&a) || isf_raa_is_top(&b)) return isf_raa_is_top(&a) && isf_raa_is_top(&b);
    return same(a.c, b.c) && same(a.u, b.u) && same(a.v, b.v) && same(a.t, b.t) && same(a.k, b.k);
}

inline void print_raa(const char* what, const isf_raa& r) {
    std::fprintf(stderr, "%s {c %a, u %a, v %a, t %a, k %a}\n", what, r.c, r.u, r.v, r.t, r.k);
}

[[noreturn]] inline void mismatch(const Graph& g, const char* what) {
    std::fprintf(stderr, "JIT and interpreter differ: %s\ngraph:\n%s", what, print_graph(g).c_str());
    std::abort();
}

// One JIT per CPU for the process: the host's instructions and the baseline's (--cpu generic).
inline Jit& jit(Jit::Cpu cpu) {
    auto make = [](Jit::Cpu c) {
        std::string err;
        auto p = Jit::create(err, c);
        if (!p) {
            std::fprintf(stderr, "cannot create the JIT: %s\n", err.c_str());
            std::abort();
        }
        return p;
    };
    if (cpu == Jit::Cpu::Generic) {
        static std::unique_ptr<Jit> g = make(Jit::Cpu::Generic);
        return *g;
    }
    static std::unique_ptr<Jit> h = make(Jit::Cpu::Host);
    return *h;
}

// The kernels of a graph for one CPU, compared against the interpreter (NaN as NaN: its bits are the
// instructions' choice); the code is freed on destruction.
struct CpuDiff {
    const Graph& g;
    Jit::Cpu cpu;
    Kernels k;
    Interpreter interp;
    std::vector<double> params;

    CpuDiff(const Graph& graph, Jit::Cpu c) : g(graph), cpu(c), interp(graph) {
        params = g.kernel_param_array(); // (and a 0: never an empty array)
        // a level of detail that cuts octaves across the region the points and cells sample
        const double lod[4] = {0.3, -0.2, 0.45, -1.5};
        for (size_t i = 0; i < g.lod_params; i++) params[g.params.size() + i] = lod[i];
        std::string err;
        if (!jit(cpu).compile(g, k, err)) {
            std::fprintf(stderr, "JIT failed: %s\ngraph:\n%s", err.c_str(), print_graph(g).c_str());
            std::abort();
        }
    }
    ~CpuDiff() { jit(cpu).release(k.handle); }
    CpuDiff(const CpuDiff&) = delete;
    CpuDiff& operator=(const CpuDiff&) = delete;

    void point(const double p[3]) {
        double out[4];
        k.point(p, params.data(), out);
        PointGrad r = interp.point(p, params.data());
        double want[4] = {r.value, r.grad[0], r.grad[1], r.grad[2]};
        for (int i = 0; i < 4; i++)
            if (!same(out[i], want[i])) {
                std::fprintf(stderr, "point kernel %s at p = (%a, %a, %a): JIT %a, interpreter %a\n",
                             i == 0 ? "value" : "gradient", p[0], p[1], p[2], out[i], want[i]);
                mismatch(g, cpu == Jit::Cpu::Host ? "point kernel (--cpu host)" : "point kernel (--cpu generic)");
            }
        // the value kernel is the point kernel's value alone
        if (k.value) {
            double v = k.value(p, params.data());
            if (!same(v, want[0])) {
                std::fprintf(stderr, "value kernel at p = (%a, %a, %a): JIT %a, interpreter %a\n", p[0], p[1], p[2], v,
                             want[0]);
                mismatch(g, cpu == Jit::Cpu::Host ? "value kernel (--cpu host)" : "value kernel (--cpu generic)");
            }
        }
    }
    void raa(const isf_raa xyz[3]) {
        isf_raa got;
        k.raa(xyz, params.data(), &got);
        isf_raa want = interp.raa(xyz, params.data());
        if (!same_raa(got, want)) {
            for (int i = 0; i < 3; i++) print_raa("cell", xyz[i]);
            print_raa("JIT        ", got);
            print_raa("interpreter", want);
            mismatch(g, cpu == Jit::Cpu::Host ? "rAA kernel (--cpu host)" : "rAA kernel (--cpu generic)");
        }
    }
};

// Both CPUs' kernels against the interpreter: the host's and the baseline's (what other CPUs run).
struct Diff {
    CpuDiff host, generic;
    explicit Diff(const Graph& graph) : host(graph, Jit::Cpu::Host), generic(graph, Jit::Cpu::Generic) {}
    void point(const double p[3]) {
        host.point(p);
        generic.point(p);
    }
    void raa(const isf_raa xyz[3]) {
        host.raa(xyz);
        generic.raa(xyz);
    }
};

} // namespace isf::fuzz
