#include "jit.hpp"

#include "codegen.hpp"
#include "prune.hpp"

#include "isf/noise.h"
#include "isf/raa.h"

#include <llvm/ExecutionEngine/Orc/ExecutionUtils.h>
#include <llvm/ExecutionEngine/Orc/JITTargetMachineBuilder.h>
#include <llvm/ExecutionEngine/Orc/LLJIT.h>
#include <llvm/ExecutionEngine/Orc/ThreadSafeModule.h>
#include <llvm/IR/LLVMContext.h>
#include <llvm/Support/SmallVectorMemoryBuffer.h>
#include <llvm/Support/TargetSelect.h>
#include <llvm/Support/raw_ostream.h>

#include <chrono>
#include <map>
#include <mutex>

namespace isf {

namespace {
double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

struct Jit::Impl {
    std::unique_ptr<llvm::orc::LLJIT> jit;
    std::unique_ptr<llvm::TargetMachine> tm;      // optimising backend
    std::unique_ptr<llvm::TargetMachine> tm_fast; // non-optimising backend, for big kernels
    std::mutex mu;
    uint64_t next = 1;
    std::map<uint64_t, llvm::orc::ResourceTrackerSP> trackers;
};

Jit::Jit() : impl_(std::make_unique<Impl>()) {}
Jit::~Jit() = default;

std::unique_ptr<Jit> Jit::create(std::string& err, Cpu cpu) {
    static std::once_flag once;
    std::call_once(once, [] {
        llvm::InitializeNativeTarget();
        llvm::InitializeNativeTargetAsmPrinter();
    });
    auto jtmb = llvm::orc::JITTargetMachineBuilder::detectHost();
    if (!jtmb) {
        err = "cannot detect the host target: " + llvm::toString(jtmb.takeError());
        return nullptr;
    }
    if (cpu == Cpu::Generic) { // the baseline, as compiler/aot.cpp's --cpu generic
        jtmb->setCPU(jtmb->getTargetTriple().getArch() == llvm::Triple::x86_64 ? "x86-64" : "generic");
        jtmb->setFeatures("");
    }
    jtmb->setCodeGenOptLevel(llvm::CodeGenOptLevel::None);
    auto tm_fast = jtmb->createTargetMachine();
    jtmb->setCodeGenOptLevel(llvm::CodeGenOptLevel::Default);
    auto tm = jtmb->createTargetMachine();
    if (!tm || !tm_fast) {
        err = "cannot create a target machine: " + llvm::toString(tm ? tm_fast.takeError() : tm.takeError());
        return nullptr;
    }
    auto jit = llvm::orc::LLJITBuilder().setJITTargetMachineBuilder(*jtmb).create();
    if (!jit) {
        err = "cannot create the JIT: " + llvm::toString(jit.takeError());
        return nullptr;
    }
    // libm (exp, log, pow, sin, cos, ...) comes from the process
    auto gen = llvm::orc::DynamicLibrarySearchGenerator::GetForCurrentProcess((*jit)->getDataLayout().getGlobalPrefix());
    if (!gen) {
        err = "cannot search the process for symbols: " + llvm::toString(gen.takeError());
        return nullptr;
    }
    (*jit)->getMainJITDylib().addGenerator(std::move(*gen));
    // the rAA rules: the kernels call the natively compiled runtime
    llvm::orc::SymbolMap rules;
    auto& es = (*jit)->getExecutionSession();
    auto def = [&](const char* name, auto* fn) {
        rules[es.intern(name)] = {llvm::orc::ExecutorAddr::fromPtr(fn), llvm::JITSymbolFlags::Exported};
    };
#define RULE(name) def("isf_raa_" #name, &isf_raa_##name);
    RULE(const) RULE(var) RULE(scale) RULE(divc) RULE(powi) RULE(neg) RULE(add) RULE(sub) RULE(mul) RULE(div) RULE(square)
    RULE(pow) RULE(sqrt) RULE(exp) RULE(log) RULE(sin) RULE(cos) RULE(abs) RULE(min) RULE(max) RULE(floor)
    RULE(fract) RULE(lt) RULE(le) RULE(gt) RULE(ge) RULE(eq) RULE(ne) RULE(and) RULE(or) RULE(not) RULE(select)
    RULE(perlin) RULE(sparse) RULE(worley) RULE(fractal) RULE(fractal_lod) RULE(min_choice) RULE(max_choice) RULE(select_choice) RULE(min_spec) RULE(max_spec) RULE(select_spec)
#undef RULE
#define BATCH(name) def("isf_raa_" #name "_n", &isf_raa_##name##_n);
    BATCH(const) BATCH(exact) BATCH(var) BATCH(scale) BATCH(divc) BATCH(powi) BATCH(neg) BATCH(add) BATCH(sub) BATCH(mul)
    BATCH(div) BATCH(square) BATCH(pow) BATCH(sqrt) BATCH(exp) BATCH(log) BATCH(sin) BATCH(cos) BATCH(abs) BATCH(min)
    BATCH(max) BATCH(floor) BATCH(fract) BATCH(lt) BATCH(le) BATCH(gt) BATCH(ge) BATCH(eq) BATCH(ne) BATCH(and) BATCH(or)
    BATCH(not) BATCH(select) BATCH(perlin) BATCH(sparse) BATCH(worley) BATCH(fractal) BATCH(fractal_lod) BATCH(min_spec) BATCH(max_spec)
    BATCH(select_spec)
#undef BATCH
    def("isf_perlin", &isf_perlin);
    def("isf_sparse", &isf_sparse);
    def("isf_worley", &isf_worley);
    def("isf_fractal", &isf_fractal);
    def("isf_fractal_lod", &isf_fractal_lod);
    def("isf_lod_depth", &isf_lod_depth);
    def("isf_raa_lod_depth", &isf_raa_lod_depth);
    def("isf_raa_lod_depth_n", &isf_raa_lod_depth_n);
    if (auto e = (*jit)->getMainJITDylib().define(llvm::orc::absoluteSymbols(std::move(rules)))) {
        err = "cannot define the rAA rules: " + llvm::toString(std::move(e));
        return nullptr;
    }
    std::unique_ptr<Jit> j(new Jit());
    j->impl_->jit = std::move(*jit);
    j->impl_->tm = std::move(*tm);
    j->impl_->tm_fast = std::move(*tm_fast);
    return j;
}

std::string Jit::cpu() const { return impl_->tm->getTargetCPU().str(); }

bool Jit::compile(const Graph& g, Kernels& out, std::string& err, JitTimings* timings, const JitOptions& opt) {
    std::lock_guard<std::mutex> lock(impl_->mu);
    auto t0 = std::chrono::steady_clock::now();
    uint64_t id = impl_->next++;
    KernelNames names{"isf_kernel_point_" + std::to_string(id), "isf_kernel_raa_" + std::to_string(id),
                      "isf_kernel_value_" + std::to_string(id), {}, {}, {}, "isf_kernel_raa_batch_" + std::to_string(id), {}};
    if (raa_batch_slots(g) > kMaxBatchSlots) names.raa_batch.clear();
    std::shared_ptr<const PruneTable> prune;
    if (opt.prune) {
        auto t = std::make_shared<PruneTable>(prune_table(g));
        if (!t->empty()) {
            prune = t;
            names.point_spec = "isf_kernel_point_spec_" + std::to_string(id);
            names.raa_spec = "isf_kernel_raa_spec_" + std::to_string(id);
            names.value_spec = "isf_kernel_value_spec_" + std::to_string(id);
            if (!names.raa_batch.empty()) names.raa_batch_spec = "isf_kernel_raa_batch_spec_" + std::to_string(id);
        }
    }
    // Three modules: the plain kernels; the specialised point and value kernels; the specialised rAA
    // kernels, whose time is in their rules, not their own code, and whose branches make the optimiser
    // and the backend slow: not optimised (codegen.hpp, kFastCodegenSpecNodes).
    auto ctx = std::make_unique<llvm::LLVMContext>();
    KernelNames plain = names, spec_pv, spec_raa;
    plain.point_spec.clear(), plain.raa_spec.clear(), plain.value_spec.clear(), plain.raa_batch_spec.clear();
    spec_pv.point.clear(), spec_pv.raa.clear(), spec_pv.value.clear(), spec_pv.raa_batch.clear();
    spec_raa = spec_pv;
    spec_pv.point_spec = names.point_spec, spec_pv.value_spec = names.value_spec;
    spec_raa.raa_spec = names.raa_spec, spec_raa.raa_batch_spec = names.raa_batch_spec;
    auto m = build_kernels(*ctx, g, plain, err);
    if (!m) return false;
    std::unique_ptr<llvm::Module> mpv, mraa;
    if (prune) {
        mpv = build_kernels(*ctx, g, spec_pv, err, prune.get(), opt.spec_loop);
        if (!mpv) return false;
        mraa = build_kernels(*ctx, g, spec_raa, err, prune.get());
        if (!mraa) return false;
    }
    if (timings) timings->build_ms = ms_since(t0);
    auto& jd = impl_->jit->getMainJITDylib();
    auto rt = jd.createResourceTracker();
    double opt_ms = 0, codegen_ms = 0;
    auto add = [&](llvm::Module& mod, bool fast, int level) {
        mod.setDataLayout(impl_->jit->getDataLayout());
        mod.setTargetTriple(impl_->tm->getTargetTriple().str());
        auto t1 = std::chrono::steady_clock::now();
        optimize_module(mod, *impl_->tm, level);
        opt_ms += ms_since(t1);
        auto t2 = std::chrono::steady_clock::now();
        llvm::SmallVector<char, 0> obj;
        if (!emit_object(mod, fast ? *impl_->tm_fast : *impl_->tm, obj, err)) return false;
        auto buf = std::make_unique<llvm::SmallVectorMemoryBuffer>(std::move(obj), mod.getName().str() + ".o", false);
        if (auto e = impl_->jit->addObjectFile(rt, std::move(buf))) {
            err = "JIT: " + llvm::toString(std::move(e));
            return false;
        }
        codegen_ms += ms_since(t2);
        return true;
    };
    bool spec_fast = g.size() > kFastCodegenSpecNodes;
    bool ok = add(*m, g.size() > kFastCodegenNodes, opt.opt_level) &&
              (!mpv || add(*mpv, spec_fast, spec_fast ? std::min(opt.opt_level, 1) : opt.opt_level)) &&
              (!mraa || add(*mraa, true, 0));
    if (timings) timings->optimize_ms = opt_ms, timings->codegen_ms = codegen_ms;
    if (!ok) {
        if (auto e = rt->remove()) llvm::consumeError(std::move(e));
        return false;
    }
    auto p = impl_->jit->lookup(names.point);
    if (!p) {
        err = "JIT lookup: " + llvm::toString(p.takeError());
        return false;
    }
    auto r = impl_->jit->lookup(names.raa);
    if (!r) {
        err = "JIT lookup: " + llvm::toString(r.takeError());
        return false;
    }
    auto v = impl_->jit->lookup(names.value);
    if (!v) {
        err = "JIT lookup: " + llvm::toString(v.takeError());
        return false;
    }
    out = Kernels{};
    if (!names.raa_batch.empty()) {
        auto rb = impl_->jit->lookup(names.raa_batch);
        if (!rb) {
            err = "JIT lookup: " + llvm::toString(rb.takeError());
            return false;
        }
        out.raa_batch = rb->toPtr<isf_raa_batch_fn>();
    }
    out.point = p->toPtr<isf_point_fn>();
    out.raa = r->toPtr<isf_raa_fn>();
    out.value = v->toPtr<isf_value_fn>();
    out.handle = id;
    out.nparams = int(g.params.size());
    out.lod = g.lod_params != 0;
    if (prune) {
        auto ps = impl_->jit->lookup(names.point_spec);
        auto rs = impl_->jit->lookup(names.raa_spec);
        auto vs = impl_->jit->lookup(names.value_spec);
        llvm::Expected<llvm::orc::ExecutorAddr> rbs = llvm::orc::ExecutorAddr();
        if (!names.raa_batch_spec.empty()) rbs = impl_->jit->lookup(names.raa_batch_spec);
        if (!ps || !rs || !vs || !rbs) {
            err = "JIT lookup of the specialised kernels failed";
            if (!ps) llvm::consumeError(ps.takeError());
            if (!rs) llvm::consumeError(rs.takeError());
            if (!vs) llvm::consumeError(vs.takeError());
            if (!rbs) llvm::consumeError(rbs.takeError());
            return false;
        }
        out.point_spec = ps->toPtr<isf_point_spec_fn>();
        out.raa_spec = rs->toPtr<isf_raa_spec_fn>();
        out.value_spec = vs->toPtr<isf_value_spec_fn>();
        if (!names.raa_batch_spec.empty()) out.raa_batch_spec = rbs->toPtr<isf_raa_batch_spec_fn>();
        out.prune = prune;
        out.prune_info = prune->info();
    }
    impl_->trackers[id] = rt;
    return true;
}

void Jit::release(uint64_t handle) {
    std::lock_guard<std::mutex> lock(impl_->mu);
    auto it = impl_->trackers.find(handle);
    if (it == impl_->trackers.end()) return;
    if (auto e = it->second->remove()) llvm::consumeError(std::move(e));
    impl_->trackers.erase(it);
}

bool Jit::emit_llvm(const Graph& g, std::string& ir, std::string& err, const JitOptions& opt) {
    std::lock_guard<std::mutex> lock(impl_->mu);
    llvm::LLVMContext ctx;
    PruneTable prune = prune_table(g);
    KernelNames names;
    if (opt.prune && !prune.empty()) names.point_spec = "isf_kernel_point_spec", names.raa_spec = "isf_kernel_raa_spec",
                                     names.value_spec = "isf_kernel_value_spec";
    auto m = build_kernels(ctx, g, names, err, &prune);
    if (!m) return false;
    m->setDataLayout(impl_->jit->getDataLayout());
    m->setTargetTriple(impl_->tm->getTargetTriple().str());
    optimize_module(*m, *impl_->tm, opt.opt_level);
    llvm::raw_string_ostream os(ir);
    m->print(os, nullptr);
    return true;
}

} // namespace isf
