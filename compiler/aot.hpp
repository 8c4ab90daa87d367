// Ahead-of-time kernels (isfc compile): a surface's three kernels and its descriptor, an
// isf_aot_surface (runtime/include/isf/isf.h), as a relocatable object file that an application links
// with libisf_runtime alone.  The kernels are those the JIT makes (the same IR, the same O2 pipeline,
// the same choice of backend by size), compiled position-independent for a portable or the host CPU.
// No LLVM type appears in this header.
#pragma once
#include "graph.hpp"
#include "scene.hpp"

#include <string>

namespace isf {

struct AotOptions {
    std::string name;       // a C identifier: the symbols are isf_aot_NAME and isf_aot_NAME_{point,raa,value}
    std::string source;     // the file compiled, as the descriptor records it
    bool host_cpu = false;  // false: the target's baseline (x86-64), runs anywhere; true: the JIT's host CPU and features
    int opt_level = 2;      // the IR optimiser's level, as the JIT's
};

// Whether s is a C identifier, [A-Za-z_][A-Za-z0-9_]*.
bool is_c_identifier(const std::string& s);

// The NAME for a file: its base name without the extension, each character that cannot be in an
// identifier replaced by '_', and '_' before a leading digit ("fig-8.isf": "fig_8"; "3d.isf": "_3d").
std::string aot_name_for(const std::string& path);

// Compiles g (outputs[0]) and scene into an ELF relocatable object, returned in `object`.  Returns
// false with err set on an internal error (an invalid name included).
bool compile_aot(const Graph& g, const Scene& scene, const AotOptions& opt, std::string& object, std::string& err);

} // namespace isf
