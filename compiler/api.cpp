// The C API's compile functions (isf/isf.h): source text to an isf_surface through the frontend and
// the JIT.  The rest of the API is the runtime's (runtime/api.c); a surface made here differs only in
// that destroying it frees the JIT's code of its kernels.  One JIT serves the whole process, made on
// first use.
#include "frontend.hpp"
#include "jit.hpp"
#include "prune.hpp"
#include "scene_render.hpp"

#include "isf_api_internal.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace {

isf::Jit* process_jit(std::string& err) {
    static std::once_flag once;
    static isf::Jit* jit = nullptr; // never freed: surfaces may outlive anything static
    static std::string why;
    std::call_once(once, [] { jit = isf::Jit::create(why).release(); });
    if (!jit) err = why;
    return jit;
}

struct Code {
    isf::Jit* jit;
    uint64_t handle;
    std::shared_ptr<const isf::PruneTable> prune; // what the surface's prune info points into
    isf_prune_info info{};
};
extern "C" void release_code(void* p) {
    auto* c = static_cast<Code*>(p);
    c->jit->release(c->handle);
    delete c;
}

isf_status failed(isf_surface** out, isf_status st, const std::string& message, const std::vector<int>& lines = {},
                  const std::vector<int>& cols = {}, const std::vector<std::string>& msgs = {}) {
    std::vector<const char*> m;
    for (const auto& s : msgs) m.push_back(s.c_str());
    *out = isf_surface_make_failed(message.c_str(), msgs.size(), lines.data(), cols.data(), m.data());
    return *out ? st : ISF_ERROR_MEMORY;
}

} // namespace

namespace {

isf_status compile_text(const std::string& text, const std::string& n, isf_surface** out) {
    try {
        auto fr = isf::compile_source(n, text);
        if (!fr->ok) {
            std::vector<int> lines, cols;
            std::vector<std::string> msgs;
            for (const isf::Diagnostic& d : fr->diags.all()) {
                if (d.severity != isf::Severity::Error) continue;
                int line = 0, col = 0;
                if (d.span.file < fr->sources.size()) {
                    isf::LineCol lc = fr->sources.line_col(d.span.file, d.span.begin);
                    line = int(lc.line), col = int(lc.col);
                }
                lines.push_back(line), cols.push_back(col), msgs.push_back(d.message);
            }
            return failed(out, ISF_ERROR_COMPILE, fr->messages(), lines, cols, msgs);
        }
        std::string err;
        isf::Jit* jit = process_jit(err);
        if (!jit) return failed(out, ISF_ERROR_UNSUPPORTED, "cannot start the JIT: " + err);
        isf::Kernels k;
        isf::JitOptions jo;
        jo.plain_raa = false; // (a pruned render never calls them: isf::JitOptions::plain_raa)
        if (!jit->compile(fr->graph, k, err, nullptr, jo)) return failed(out, ISF_ERROR_COMPILE, err);
        std::vector<const char*> names;
        std::vector<double> defaults;
        for (const auto& p : fr->graph.params) names.push_back(p.name.c_str()), defaults.push_back(p.value);
        isf_scene sc = isf::scene_c(fr->scene);
        auto* code = new Code{jit, k.handle, k.prune, {}};
        *out = isf_surface_make(n.c_str(), k.point, k.raa, k.value, int(names.size()), names.data(), defaults.data(), &sc,
                                release_code, code);
        if (!*out) {
            release_code(code);
            return ISF_ERROR_MEMORY;
        }
        if (code->prune) {
            code->info = k.prune_info;
            isf__surface_set_prune(*out, k.point_spec, k.raa_spec, k.value_spec, &code->info);
        }
        isf__surface_set_batch(*out, k.raa_batch, code->prune ? k.raa_batch_spec : nullptr);
        isf__surface_set_points(*out, k.point_batch, k.value_batch, code->prune ? k.point_batch_spec : nullptr,
                                code->prune ? k.value_batch_spec : nullptr);
        isf__surface_set_lod(*out, fr->graph.lod_params != 0);
        return ISF_OK;
    } catch (const std::bad_alloc&) {
        return ISF_ERROR_MEMORY;
    } catch (const std::exception& e) {
        return failed(out, ISF_ERROR_COMPILE, std::string("internal error: ") + e.what());
    }
}

} // namespace

extern "C" isf_status isf_surface_compile(const char* source, const char* name, isf_surface** out) {
    if (!out) return ISF_ERROR_ARGUMENT;
    *out = nullptr;
    if (!source) return ISF_ERROR_ARGUMENT;
    return compile_text(source, name ? name : "<source>", out);
}

extern "C" isf_status isf_surface_compile_file(const char* path, isf_surface** out) {
    if (!out) return ISF_ERROR_ARGUMENT;
    *out = nullptr;
    if (!path) return ISF_ERROR_ARGUMENT;
    std::ifstream in(path, std::ios::binary);
    if (!in.is_open()) return failed(out, ISF_ERROR_IO, std::string("cannot read '") + path + "': " + std::strerror(errno));
    std::stringstream ss;
    ss << in.rdbuf();
    if (in.bad()) return failed(out, ISF_ERROR_IO, std::string("cannot read '") + path + "'");
    return compile_text(ss.str(), path, out);
}
