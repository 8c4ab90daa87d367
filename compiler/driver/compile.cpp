// isfc compile FILE.isf -o OUT.o: the surface's kernels and its descriptor (isf_aot_NAME, an
// isf_aot_surface of isf.h) ahead of time, as a relocatable object file: an application links it with
// libisf_runtime and renders without LLVM (compiler/aot.hpp).  The output is checked before any work
// and written atomically; the input is never overwritten.
#include "aot.hpp"
#include "cli.hpp"
#include "image_io.hpp"

#include <cstdio>

namespace isf::cli {

int cmd_compile(const Args& a) {
    a.only({"-o", "--name", "--cpu", "-q", "--quiet"});
    if (a.positional.empty()) usage_error("'compile' needs a FILE.isf");
    if (a.positional.size() != 1) usage_error("'compile' takes one FILE.isf");
    if (!a.has("-o")) usage_error("'compile' needs -o FILE.o, the object file to write");
    const std::string input = a.positional[0];
    const std::string out_path = a.value("-o");
    if (out_path.size() < 3 || out_path.compare(out_path.size() - 2, 2, ".o") != 0 || out_path[out_path.size() - 3] == '/')
        usage_error("'compile' writes an object file: -o needs a name ending in .o, not '" + out_path + "'");
    std::string cpu = a.value("--cpu", "generic");
    if (cpu != "generic" && cpu != "host")
        usage_error("'--cpu' is generic (the baseline of the architecture: runs on any of its CPUs) or host (this "
                    "machine's CPU), not '" + cpu + "'");
    std::string name = a.has("--name") ? a.value("--name") : aot_name_for(input);
    if (!is_c_identifier(name))
        usage_error("'--name' needs a C identifier (letters, digits and '_', not a digit first), not '" + name + "'");
    bool quiet = a.has("-q") || a.has("--quiet");

    // the output is checked before any work (and is never the input)
    std::string why = check_output_file(out_path, input);
    if (!why.empty()) {
        std::fprintf(stderr, "isfc: error: %s\n", why.c_str());
        return 1;
    }
    auto fr = front(a);
    if (!fr) return 1;
    AotOptions opt;
    opt.name = name;
    opt.source = input;
    opt.host_cpu = cpu == "host";
    std::string object, err;
    if (!compile_aot(fr->graph, fr->scene, opt, object, err)) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    err = write_text_file(out_path, object);
    if (!err.empty()) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    if (!quiet) {
        size_t n = fr->graph.params.size();
        std::fprintf(stderr, "isfc: wrote %s (%s: %zu param%s; declare it as: extern const isf_aot_surface isf_aot_%s;)\n",
                     out_path.c_str(), name.c_str(), n, n == 1 ? "" : "s", name.c_str());
    }
    return 0;
}

} // namespace isf::cli
