// isfc import FILE.vm -o FILE.isf: a peer model in the .vm text format of Fidget and MPR translated to an
// isf file (lang/vm.hpp), to read, edit, or render with other settings.  `isfc check/render FILE.vm`
// translate it on the fly; this writes the translation down.
#include "cli.hpp"
#include "image_io.hpp"

#include "lang/vm.hpp"

#include <cstdio>

namespace isf::cli {

int cmd_import(const Args& a) {
    a.only({"-o"});
    if (a.positional.empty()) usage_error("'import' needs a FILE.vm");
    if (a.positional.size() != 1) usage_error("'import' takes one FILE.vm");
    if (!a.has("-o")) usage_error("'import' needs -o FILE.isf, the file to write");
    const std::string& input = a.positional[0];
    const std::string out_path = a.value("-o");
    if (!is_vm_path(input)) usage_error("'import' reads a .vm file, not '" + input + "'");
    // the output is checked before any work (and is never the input)
    std::string why = check_output_file(out_path, input);
    if (!why.empty()) {
        std::fprintf(stderr, "isfc: error: %s\n", why.c_str());
        return 1;
    }
    std::string text, err, isf;
    if (!read_file(input, text, err)) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    if (!vm_to_isf(input, text, isf, err)) {
        std::fputs(err.c_str(), stderr);
        return 1;
    }
    // The translator checks every clause, but comments pass through as they are (an invalid UTF-8 byte
    // among them is the compiler's to find): only a file that compiles is written.
    auto r = compile_source(input, isf);
    std::string msgs = r->messages(a.color);
    if (!msgs.empty()) std::fputs(msgs.c_str(), stderr);
    if (!r->ok) return 1;
    err = write_text_file(out_path, isf);
    if (!err.empty()) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    std::fprintf(stderr, "isfc: wrote %s\n", out_path.c_str());
    return 0;
}

} // namespace isf::cli
