// libFuzzer target: arbitrary bytes as a peer model in Fidget's .vm format (lang/vm.hpp).  The
// translation either fails with a diagnostic in the compiler's format ("name:line:col: error: ...") or
// gives isf source text, which then goes through the whole front end like fuzz_frontend's inputs (no
// internal compiler error; a compiled graph verifies).  Seeds: tests/fuzz/corpus/fuzz_vm/, and the peer
// models in ../shared/models/ when they are there (scripts/fuzz.sh; they are data, not the project's).
#include "fuzz_support.hpp"

#include "compiler/frontend.hpp"
#include "lang/vm.hpp"

using namespace isf;

#ifndef ISF_FUZZ_ENTRY
#define ISF_FUZZ_ENTRY LLVMFuzzerTestOneInput
#endif
extern "C" int ISF_FUZZ_ENTRY(const uint8_t* data, size_t size) {
    std::string text(reinterpret_cast<const char*>(data), size), isf_text, error;
    bool cut = size > 0 && (data[0] & 1);
    if (!vm_to_isf("fuzz.vm", text, isf_text, error, cut)) {
        if (error.rfind("fuzz.vm:", 0) != 0 || error.find(": error: ") == std::string::npos || error.back() != '\n') {
            std::fprintf(stderr, "vm_to_isf failed without a diagnostic in the compiler's format:\n%s\n", error.c_str());
            std::abort();
        }
        return 0;
    }
    FrontendOptions opt;
    opt.lower.max_nodes = 100'000;
    opt.max_seconds = 0;
    auto r = compile_source("fuzz.vm", isf_text, opt);
    for (const Diagnostic& d : r->diags.all())
        if (d.message.rfind("internal compiler error", 0) == 0) {
            std::fprintf(stderr, "%s", r->messages().c_str());
            std::abort();
        }
    if (r->ok && !r->graph.verify().empty()) {
        std::fprintf(stderr, "compile_source returned a bad graph: %s\n", r->graph.verify().c_str());
        std::abort();
    }
    return 0;
}
