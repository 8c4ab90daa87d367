// Shared by the tests: compile isf source to a graph and kernels, read files, run isfc.
#pragma once
#include "compiler/frontend.hpp"
#include "compiler/interp.hpp"
#include "compiler/jit.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

namespace isf::test {

// One JIT per CPU for the whole test process: the host CPU's instructions (what isfc runs), or the
// architecture's baseline (what `isfc compile --cpu generic` emits, and what any other CPU of the
// architecture runs the same way).  A test of generated code runs on both (both_cpus below).
inline Jit& jit(Jit::Cpu cpu = Jit::Cpu::Host) {
    auto make = [](Jit::Cpu c) {
        std::string err;
        auto p = Jit::create(err, c);
        if (!p) throw std::runtime_error("cannot create the JIT: " + err);
        return p;
    };
    if (cpu == Jit::Cpu::Generic) {
        static std::unique_ptr<Jit> g = make(Jit::Cpu::Generic);
        return *g;
    }
    static std::unique_ptr<Jit> h = make(Jit::Cpu::Host);
    return *h;
}
inline constexpr Jit::Cpu both_cpus[] = {Jit::Cpu::Host, Jit::Cpu::Generic};
inline const char* cpu_name(Jit::Cpu c) { return c == Jit::Cpu::Host ? "--cpu host" : "--cpu generic"; }

// Compiles source; throws with the diagnostics when it does not compile.
inline std::unique_ptr<FrontendResult> compile_ok(const std::string& source, const std::string& name = "test.isf") {
    auto r = compile_source(name, source);
    if (!r->ok) throw std::runtime_error("does not compile:\n" + r->messages());
    return r;
}

// The diagnostics of source that must fail to compile ("" if it compiled).
inline std::string compile_errors(const std::string& source, const std::string& name = "test.isf") {
    auto r = compile_source(name, source);
    return r->ok ? std::string() : r->messages();
}

inline Kernels kernels(const Graph& g, Jit::Cpu cpu = Jit::Cpu::Host, const JitOptions& opt = {},
                       JitTimings* timings = nullptr) {
    Kernels k;
    std::string err;
    if (!jit(cpu).compile(g, k, err, timings, opt)) throw std::runtime_error("JIT: " + err);
    return k;
}

// The same double: bit for bit (so +0 and -0 differ), except that every NaN equals every NaN (payloads
// and signs differ between CPUs and code paths: never compare NaN bit patterns).
inline bool same_double(double a, double b) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// The same rAA value: its seven doubles (affine part and hull) bit for bit, NaN as NaN.
inline bool same_raa_bits(const isf_raa& a, const isf_raa& b) {
    return same_double(a.c, b.c) && same_double(a.u, b.u) && same_double(a.v, b.v) && same_double(a.t, b.t) &&
           same_double(a.k, b.k) && same_double(a.lo, b.lo) && same_double(a.hi, b.hi);
}

inline std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// s, n times.
inline std::string repeat(const std::string& s, size_t n) {
    std::string r;
    r.reserve(s.size() * n);
    for (size_t i = 0; i < n; i++) r += s;
    return r;
}

inline std::string source_path(const std::string& rel) { return std::string(ISF_SOURCE_DIR) + "/" + rel; }

// The default param values of a graph.
inline std::vector<double> default_params(const Graph& g) {
    return g.kernel_param_array(); // (the level of detail's 0, then a 0: never an empty array)
}

// The property tests' multiplier of their case counts: ISF_PROPERTY_SCALE=<n> (default 1).
inline int property_scale() {
    const char* s = std::getenv("ISF_PROPERTY_SCALE");
    int n = s ? std::atoi(s) : 1;
    return n < 1 ? 1 : n;
}

// An rAA value, every coefficient to the last bit.
inline std::string show_raa(const isf_raa& r) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "{c %a, u %a, v %a, t %a, k %a}", r.c, r.u, r.v, r.t, r.k);
    return buf;
}

} // namespace isf::test
