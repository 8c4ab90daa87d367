// libFuzzer target: arbitrary bytes as an .isf file through the whole front end (lexer, parser, name
// resolution, lowering, passes: isf::compile_source), its diagnostics formatted.  When the input
// compiles, the optimised graph is evaluated by the interpreter (point and rAA) and, when it is small,
// JIT-compiled and compared against the interpreter under the conformance rules (a mismatch aborts).
#include "fuzz_support.hpp"

#include "compiler/frontend.hpp"

using namespace isf;
using namespace isf::fuzz;

namespace {
constexpr size_t kMaxJitNodes = 400; // larger graphs: the interpreter only (the JIT costs ~ms per 100 nodes)
}

// The unit test tests/unit/fuzz_regressions_test.cpp includes this file with another entry name.
#ifndef ISF_FUZZ_ENTRY
#define ISF_FUZZ_ENTRY LLVMFuzzerTestOneInput
#endif
extern "C" int ISF_FUZZ_ENTRY(const uint8_t* data, size_t size) {
    std::string text(reinterpret_cast<const char*>(data), size);
    FrontendOptions opt;
    // Exponential inlining is cut at 100k nodes (not 2M) so that one input stays well under a second
    // under the sanitizers; the error path is the same.
    opt.lower.max_nodes = 100'000;
    // No wall-clock limit: the outcome of an input must not depend on the machine's load (libFuzzer's
    // -timeout catches a hang).
    opt.max_seconds = 0;
    auto r = compile_source("fuzz.isf", text, opt);
    std::string msgs = r->messages();
    if (!r->ok) {
        if (!r->diags.has_errors()) {
            std::fprintf(stderr, "compile_source failed without an error\n%s", msgs.c_str());
            std::abort();
        }
        // an exception escaped the front end (compile_source reports it as an internal error)
        for (const Diagnostic& d : r->diags.all())
            if (d.message.rfind("internal compiler error", 0) == 0) {
                std::fprintf(stderr, "%s", msgs.c_str());
                std::abort();
            }
        return 0;
    }
    const Graph& g = r->graph;
    std::string bad = g.verify();
    if (!bad.empty() || g.outputs.empty()) {
        std::fprintf(stderr, "compile_source returned a bad graph: %s\n", bad.c_str());
        std::abort();
    }
    const double pts[][3] = {{0, 0, 0}, {0.5, -1.25, 2}, {3, 1e-310, -7}};
    isf_raa cell[3] = {{0.25, 0.5, 0, 0, 0.01}, {-1, 0, 0.5, 0, 0.01}, {2, 0, 0, 0.5, 0.01}};
    if (g.size() <= kMaxJitNodes) {
        Diff d(g);
        for (const auto& p : pts) d.point(p);
        d.raa(cell);
    } else {
        Interpreter interp(g);
        std::vector<double> params = g.kernel_param_array();
        for (const auto& p : pts) (void)interp.point(p, params.data());
        (void)interp.raa(cell, params.data());
    }
    return 0;
}
