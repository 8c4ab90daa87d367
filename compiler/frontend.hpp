// The front door of the compiler: .isf source text to an optimised graph and scene settings.
// Parse (prelude and file), resolve names, lower, run the pass pipeline.  Runs on a thread of its own
// with a large stack, so that deep (but within the limits) input never exhausts the caller's stack.
#pragma once
#include "graph.hpp"
#include "lower.hpp"
#include "scene.hpp"

#include "lang/diagnostics.hpp"
#include "lang/parser.hpp"
#include "lang/resolve.hpp"

#include <functional>
#include <memory>
#include <string>

namespace isf {

struct FrontendOptions {
    ParseLimits parse;
    LowerLimits lower;
    // The optimised graph may have at most this many nodes: the JIT's time grows faster than
    // linearly with a kernel's size (bench/compile_scaling: 20000 nodes 3.8 s, 40000 10 s, 60000 19 s),
    // so bigger surfaces get an error instead of a compile of minutes.  isfc --max-nodes.
    size_t max_kernel_nodes = 50'000;
    // Seconds the frontend may take (parse to passes); lowering checks it as it goes (0: no limit).
    double max_seconds = 60;
    // Called after each pass with its name and result (isfc emit-ir --after-each); "lowered" first.
    std::function<void(const char*, const Graph&)> after_each;
};

struct FrontendTimings {
    double parse_ms = 0, resolve_ms = 0, lower_ms = 0, passes_ms = 0;
};

struct FrontendResult {
    SourceManager sources;
    Diagnostics diags;
    std::unique_ptr<Module> module; // the ASTs (kept: diagnostics and the REPL refer to them)
    Graph graph;                    // optimised; outputs[0] = surface
    Scene scene;
    FrontendTimings timings;
    bool ok = false;
    // The formatted diagnostics (errors and warnings), for printing.
    std::string messages(bool color = false) const { return format_diagnostics(sources, diags, color); }
};

// name is what diagnostics call the file (its path).
std::unique_ptr<FrontendResult> compile_source(const std::string& name, const std::string& text,
                                               const FrontendOptions& opt = {});

// The prelude's source text (lang/prelude.isf).
const char* prelude_source();

} // namespace isf
