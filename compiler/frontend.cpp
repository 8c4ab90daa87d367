#include "frontend.hpp"

#include "pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <pthread.h>
#include <stdexcept>

extern const unsigned char isf_prelude_text[];
extern const unsigned long isf_prelude_text_size;

namespace isf {

const char* prelude_source() { return reinterpret_cast<const char*>(isf_prelude_text); }

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Job {
    const std::string* name;
    const std::string* text;
    const FrontendOptions* opt;
    FrontendResult* res;
    std::string internal_error;
};

void run(Job& job) {
    FrontendResult& r = *job.res;
    const FrontendOptions& opt = *job.opt;
    auto t0 = std::chrono::steady_clock::now();
    r.module = std::make_unique<Module>();
    uint32_t pf = r.sources.add("<prelude>", std::string(prelude_source(), isf_prelude_text_size));
    uint32_t uf = r.sources.add(*job.name, *job.text);
    r.module->programs.push_back(parse(r.sources, pf, r.diags, opt.parse));
    r.module->programs.push_back(parse(r.sources, uf, r.diags, opt.parse));
    r.timings.parse_ms = ms_since(t0);
    auto t1 = std::chrono::steady_clock::now();
    resolve(*r.module, r.diags);
    r.timings.resolve_ms = ms_since(t1);
    if (r.diags.has_errors()) return;
    auto t2 = std::chrono::steady_clock::now();
    Lowered low;
    LowerLimits limits = opt.lower;
    if (opt.max_seconds > 0) {
        limits.seconds = opt.max_seconds;
        limits.deadline = std::min(limits.deadline, t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                             std::chrono::duration<double>(opt.max_seconds)));
    }
    bool ok = lower(*r.module, r.diags, low, limits);
    r.timings.lower_ms = ms_since(t2);
    if (!ok) return;
    std::string bad = low.graph.verify();
    if (!bad.empty()) throw std::logic_error("internal error after lowering: " + bad);
    if (opt.after_each) opt.after_each("lowered", low.graph);
    auto t3 = std::chrono::steady_clock::now();
    r.graph = run_pipeline(std::move(low.graph), {}, opt.after_each);
    r.scene = low.scene;
    r.timings.passes_ms = ms_since(t3);
    const SurfaceDecl* surf = r.module->surface;
    Span at = surf ? surf->span : Span{uf, 0, 0};
    if (opt.max_seconds > 0 && ms_since(t0) > 1000 * opt.max_seconds) {
        char buf[64];
        snprintf(buf, sizeof buf, "%g s", opt.max_seconds);
        r.diags.error(at, std::string("compiling took longer than the time limit (") + buf + ")");
        return;
    }
    if (r.graph.size() > opt.max_kernel_nodes) {
        r.diags.error(at, "the surface needs " + std::to_string(r.graph.size()) +
                              " operations after optimisation, more than the limit of " +
                              std::to_string(opt.max_kernel_nodes) +
                              " (compiling kernels this large takes minutes; isfc --max-nodes N raises the limit)");
        return;
    }
    r.ok = true;
}

void* thread_main(void* p) {
    Job& job = *static_cast<Job*>(p);
    try {
        run(job);
    } catch (const std::exception& e) {
        job.internal_error = e.what();
    } catch (...) {
        job.internal_error = "unknown exception";
    }
    return nullptr;
}

} // namespace

std::unique_ptr<FrontendResult> compile_source(const std::string& name, const std::string& text,
                                               const FrontendOptions& opt) {
    auto res = std::make_unique<FrontendResult>();
    Job job{&name, &text, &opt, res.get(), {}};
    // 512 MiB of address space for the stack (only the pages used are committed): the parser and the
    // lowering recurse once per nesting level, up to ParseLimits::max_depth.
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setstacksize(&attr, size_t(512) << 20);
    pthread_t th;
    if (pthread_create(&th, &attr, thread_main, &job) != 0) {
        pthread_attr_destroy(&attr);
        thread_main(&job); // no thread: run here
    } else {
        pthread_attr_destroy(&attr);
        pthread_join(th, nullptr);
    }
    if (!job.internal_error.empty()) {
        res->ok = false;
        res->diags.error(Span{uint32_t(-1), 0, 0}, "internal compiler error: " + job.internal_error);
    }
    return res;
}

} // namespace isf
