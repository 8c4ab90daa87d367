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

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>
#include <vector>

namespace isf {

namespace {
double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

struct Jit::Impl {
    std::unique_ptr<llvm::orc::LLJIT> jit;
    std::optional<llvm::orc::JITTargetMachineBuilder> jtmb; // makes the target machines of compile threads
    // A target machine pair per compile thread (a TargetMachine is not shared between threads while
    // it emits code); [0] also serves emit_llvm and cpu().
    struct Machines {
        std::unique_ptr<llvm::TargetMachine> tm;      // optimising backend
        std::unique_ptr<llvm::TargetMachine> tm_fast; // non-optimising backend, for big kernels
    };
    std::vector<Machines> machines;
    std::mutex mu;
    uint64_t next = 1;
    std::map<uint64_t, llvm::orc::ResourceTrackerSP> trackers;

    // machines[i], made when first needed (under mu).
    Machines* machine(size_t i, std::string& err);
};

namespace {
llvm::Expected<std::unique_ptr<llvm::TargetMachine>> make_tm(llvm::orc::JITTargetMachineBuilder jtmb,
                                                              llvm::CodeGenOptLevel level) {
    jtmb.setCodeGenOptLevel(level);
    return jtmb.createTargetMachine();
}
} // namespace

Jit::Impl::Machines* Jit::Impl::machine(size_t i, std::string& err) {
    while (machines.size() <= i) {
        auto tm_fast = make_tm(*jtmb, llvm::CodeGenOptLevel::None);
        auto tm = make_tm(*jtmb, llvm::CodeGenOptLevel::Default);
        if (!tm || !tm_fast) {
            err = "cannot create a target machine: " + llvm::toString(tm ? tm_fast.takeError() : tm.takeError());
            if (!tm_fast) llvm::consumeError(tm_fast.takeError()); // (both failed: the second's too)
            return nullptr;
        }
        machines.push_back({std::move(*tm), std::move(*tm_fast)});
    }
    return &machines[i];
}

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
    jtmb->setCodeGenOptLevel(llvm::CodeGenOptLevel::Default);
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
    j->impl_->jtmb = std::move(*jtmb);
    if (!j->impl_->machine(0, err)) return nullptr;
    return j;
}

std::string Jit::cpu() const { return impl_->machines[0].tm->getTargetCPU().str(); }

namespace {
// A module of its own: some kernels of the graph, built, optimised and compiled to an object file on a
// compile thread (each in its own LLVMContext).
struct Unit {
    KernelNames names;
    const PruneTable* prune = nullptr;
    int spec_loop = -1;
    bool fast = false; // the non-optimising backend
    int level = 2;     // the IR optimiser's
    double weight = 1; // its compile time, roughly, relative to the plain value kernel's
    // results
    bool ok = false;
    std::string err;
    llvm::SmallVector<char, 0> obj;
    double build_ms = 0, optimize_ms = 0, codegen_ms = 0;
};

// Every kernel's name in KernelNames.
constexpr std::string KernelNames::*kKernelFields[] = {&KernelNames::point,      &KernelNames::raa,
                                                       &KernelNames::value,      &KernelNames::point_spec,
                                                       &KernelNames::raa_spec,   &KernelNames::value_spec,
                                                       &KernelNames::raa_batch,  &KernelNames::raa_batch_spec,
                                                       &KernelNames::point_batch, &KernelNames::value_batch,
                                                       &KernelNames::point_batch_spec, &KernelNames::value_batch_spec};

// KernelNames naming no kernel (the default names cleared).
KernelNames no_kernels() {
    KernelNames n;
    for (auto f : kKernelFields) (n.*f).clear();
    return n;
}

// The kernels of b added to a's (each unit names its own).
void add_names(KernelNames& a, const KernelNames& b) {
    for (auto f : kKernelFields)
        if (!(b.*f).empty()) a.*f = b.*f;
}

// The kernels shared out among nthreads compile threads, a thread's kernels of the same settings in
// one module: the largest first, each to the thread with the least work so far (by the weights: a
// module has a fixed cost of a few ms, so a kernel a module would cost small graphs more than the
// threads save).  The grouping depends on nthreads alone, never on timing; each kernel's code is the
// same in any grouping.
std::vector<Unit> pack(std::vector<Unit> kernels, size_t nthreads) {
    std::stable_sort(kernels.begin(), kernels.end(), [](const Unit& a, const Unit& b) { return a.weight > b.weight; });
    std::vector<double> load(nthreads, 0);
    std::vector<Unit> modules;
    std::vector<size_t> owner; // per module, the thread it was packed for
    for (Unit& k : kernels) {
        size_t t = size_t(std::min_element(load.begin(), load.end()) - load.begin());
        load[t] += k.weight;
        size_t m = 0;
        while (m < modules.size() && !(owner[m] == t && modules[m].prune == k.prune && modules[m].fast == k.fast &&
                                       modules[m].level == k.level))
            m++;
        if (m < modules.size()) {
            add_names(modules[m].names, k.names);
            modules[m].weight += k.weight;
        } else {
            owner.push_back(t);
            modules.push_back(std::move(k));
        }
    }
    return modules;
}

void run_unit(Unit& u, const Graph& g, llvm::TargetMachine& tm, llvm::TargetMachine& tm_fast,
              const llvm::DataLayout& dl, const std::string& triple) {
    auto t0 = std::chrono::steady_clock::now();
    llvm::LLVMContext ctx;
    auto m = build_kernels(ctx, g, u.names, u.err, u.prune, u.spec_loop);
    if (!m) return;
    m->setDataLayout(dl);
    m->setTargetTriple(triple);
    u.build_ms = ms_since(t0);
    auto t1 = std::chrono::steady_clock::now();
    optimize_module(*m, tm, u.level);
    u.optimize_ms = ms_since(t1);
    auto t2 = std::chrono::steady_clock::now();
    if (!emit_object(*m, u.fast ? tm_fast : tm, u.obj, u.err)) return;
    u.codegen_ms = ms_since(t2);
    u.ok = true;
}
} // namespace

bool Jit::compile(const Graph& g, Kernels& out, std::string& err, JitTimings* timings, const JitOptions& opt) {
    std::lock_guard<std::mutex> lock(impl_->mu);
    auto t0 = std::chrono::steady_clock::now();
    uint64_t id = impl_->next++;
    KernelNames names{"isf_kernel_point_" + std::to_string(id), "isf_kernel_raa_" + std::to_string(id),
                      "isf_kernel_value_" + std::to_string(id), {}, {}, {}, "isf_kernel_raa_batch_" + std::to_string(id), {}, {}, {}, {}, {}};
    if (raa_batch_slots(g) > kMaxBatchSlots) names.raa_batch.clear();
    if (opt.point_batches) {
        names.point_batch = "isf_kernel_point_batch_" + std::to_string(id);
        names.value_batch = "isf_kernel_value_batch_" + std::to_string(id);
    }
    std::shared_ptr<const PruneTable> prune;
    if (opt.prune) {
        auto t = std::make_shared<PruneTable>(prune_table(g));
        if (!t->empty()) {
            prune = t;
            names.point_spec = "isf_kernel_point_spec_" + std::to_string(id);
            names.raa_spec = "isf_kernel_raa_spec_" + std::to_string(id);
            names.value_spec = "isf_kernel_value_spec_" + std::to_string(id);
            if (!names.raa_batch.empty()) names.raa_batch_spec = "isf_kernel_raa_batch_spec_" + std::to_string(id);
            if (opt.point_batches) {
                names.point_batch_spec = "isf_kernel_point_batch_spec_" + std::to_string(id);
                names.value_batch_spec = "isf_kernel_value_batch_spec_" + std::to_string(id);
            }
        }
    }
    // The kernels compiled side by side on up to opt.threads threads, in modules of their own (pack):
    // the plain kernels; the specialised point and value kernels; the specialised rAA kernels, whose
    // time is in their rules, not their own code, and whose branches make the optimiser and the
    // backend slow: not optimised (codegen.hpp, kFastCodegenSpecNodes).  Each kernel's code is the
    // same whatever the thread count.
    if (prune && !opt.plain_raa) names.raa.clear(), names.raa_batch.clear();
    std::vector<Unit> kernels;
    auto kernel = [&](std::string KernelNames::*field, const PruneTable* pt, bool fast, int level, double weight) {
        if ((names.*field).empty()) return; // (not made for this graph)
        Unit u;
        u.names = no_kernels();
        u.names.*field = names.*field;
        u.prune = pt;
        u.spec_loop = opt.spec_loop;
        u.fast = fast;
        u.level = level;
        u.weight = weight;
        kernels.push_back(std::move(u));
    };
    bool plain_fast = g.size() > kFastCodegenNodes, spec_fast = g.size() > kFastCodegenSpecNodes;
    int spec_level = spec_fast ? (opt.opt_level > 0 ? kOptCombineOnly : 0) : opt.opt_level;
    // (JitOptions::fast_point: a pruned render of a big graph shades with the plain point kernel only
    // under specialisations of many segments)
    bool point_fast = plain_fast || (opt.fast_point && prune && g.size() > kFastCodegenPointNodes);
    // (weights: the compile times measured on the colonnade and csg, relative to the plain value kernel's)
    kernel(&KernelNames::point, nullptr, point_fast, opt.opt_level, 2.5);
    kernel(&KernelNames::value, nullptr, plain_fast, opt.opt_level, 1);
    kernel(&KernelNames::raa, nullptr, plain_fast, opt.opt_level, 1);
    kernel(&KernelNames::raa_batch, nullptr, plain_fast, opt.opt_level, 1.2);
    kernel(&KernelNames::point_spec, prune.get(), spec_fast, spec_level, 3);
    kernel(&KernelNames::value_spec, prune.get(), spec_fast, spec_level, 1.5);
    kernel(&KernelNames::raa_spec, prune.get(), true, 0, 0.5);
    kernel(&KernelNames::raa_batch_spec, prune.get(), true, 0, 1);
    kernel(&KernelNames::point_batch, nullptr, plain_fast, opt.opt_level, 3);
    kernel(&KernelNames::value_batch, nullptr, plain_fast, opt.opt_level, 1.2);
    kernel(&KernelNames::point_batch_spec, prune.get(), spec_fast, spec_level, 3.5);
    kernel(&KernelNames::value_batch_spec, prune.get(), spec_fast, spec_level, 1.8);
    size_t nthreads = opt.threads > 0 ? size_t(opt.threads) : std::max(1u, std::thread::hardware_concurrency());
    nthreads = std::min(nthreads, kernels.size());
    std::vector<Unit> units = pack(std::move(kernels), nthreads);
    for (size_t i = 0; i < nthreads; i++)
        if (!impl_->machine(i, err)) return false;
    const llvm::DataLayout dl = impl_->jit->getDataLayout();
    const std::string triple = impl_->machines[0].tm->getTargetTriple().str();
    // (the modules taken in turn, the largest first: the weights are rough)
    std::stable_sort(units.begin(), units.end(), [](const Unit& a, const Unit& b) { return a.weight > b.weight; });
    std::atomic<size_t> take{0};
    auto work = [&](size_t slot) {
        auto& mc = impl_->machines[slot];
        for (size_t i; (i = take.fetch_add(1)) < units.size();) run_unit(units[i], g, *mc.tm, *mc.tm_fast, dl, triple);
    };
    std::vector<std::thread> pool;
    for (size_t i = 1; i < nthreads; i++) {
        try {
            pool.emplace_back(work, i);
        } catch (const std::system_error&) { // (no thread to be had: the others take its modules)
            break;
        }
    }
    work(0);
    for (auto& t : pool) t.join();
    double build_ms = 0, opt_ms = 0, codegen_ms = 0;
    for (const Unit& u : units) {
        if (!u.ok) {
            err = u.err;
            return false;
        }
        build_ms += u.build_ms, opt_ms += u.optimize_ms, codegen_ms += u.codegen_ms;
    }
    auto& jd = impl_->jit->getMainJITDylib();
    auto rt = jd.createResourceTracker();
    auto tl = std::chrono::steady_clock::now();
    for (Unit& u : units) {
        auto buf = std::make_unique<llvm::SmallVectorMemoryBuffer>(std::move(u.obj), "isf_kernels.o", false);
        if (auto e = impl_->jit->addObjectFile(rt, std::move(buf))) {
            err = "JIT: " + llvm::toString(std::move(e));
            if (auto e2 = rt->remove()) llvm::consumeError(std::move(e2));
            return false;
        }
    }
    codegen_ms += ms_since(tl);
    if (timings) {
        timings->build_ms = build_ms, timings->optimize_ms = opt_ms, timings->codegen_ms = codegen_ms;
        timings->threads = int(pool.size() + 1);
        timings->wall_ms = ms_since(t0);
    }
    auto p = impl_->jit->lookup(names.point);
    if (!p) {
        err = "JIT lookup: " + llvm::toString(p.takeError());
        return false;
    }
    auto r = names.raa.empty() ? llvm::Expected<llvm::orc::ExecutorAddr>(llvm::orc::ExecutorAddr()) : impl_->jit->lookup(names.raa);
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
    auto pb = names.point_batch.empty() ? llvm::Expected<llvm::orc::ExecutorAddr>(llvm::orc::ExecutorAddr()) : impl_->jit->lookup(names.point_batch);
    auto vb = names.value_batch.empty() ? llvm::Expected<llvm::orc::ExecutorAddr>(llvm::orc::ExecutorAddr()) : impl_->jit->lookup(names.value_batch);
    if (!pb || !vb) {
        err = "JIT lookup of the batched point kernels failed";
        if (!pb) llvm::consumeError(pb.takeError());
        if (!vb) llvm::consumeError(vb.takeError());
        return false;
    }
    if (!names.point_batch.empty()) out.point_batch = pb->toPtr<isf_point_batch_fn>();
    if (!names.value_batch.empty()) out.value_batch = vb->toPtr<isf_value_batch_fn>();
    out.point = p->toPtr<isf_point_fn>();
    if (!names.raa.empty()) out.raa = r->toPtr<isf_raa_fn>();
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
        llvm::Expected<llvm::orc::ExecutorAddr> pbs = llvm::orc::ExecutorAddr(), vbs = llvm::orc::ExecutorAddr();
        if (opt.point_batches) pbs = impl_->jit->lookup(names.point_batch_spec), vbs = impl_->jit->lookup(names.value_batch_spec);
        if (!ps || !rs || !vs || !rbs || !pbs || !vbs) {
            err = "JIT lookup of the specialised kernels failed";
            if (!pbs) llvm::consumeError(pbs.takeError());
            if (!vbs) llvm::consumeError(vbs.takeError());
            if (!ps) llvm::consumeError(ps.takeError());
            if (!rs) llvm::consumeError(rs.takeError());
            if (!vs) llvm::consumeError(vs.takeError());
            if (!rbs) llvm::consumeError(rbs.takeError());
            return false;
        }
        out.point_spec = ps->toPtr<isf_point_spec_fn>();
        out.raa_spec = rs->toPtr<isf_raa_spec_fn>();
        out.value_spec = vs->toPtr<isf_value_spec_fn>();
        if (opt.point_batches) {
            out.point_batch_spec = pbs->toPtr<isf_point_batch_spec_fn>();
            out.value_batch_spec = vbs->toPtr<isf_value_batch_spec_fn>();
        }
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
    m->setTargetTriple(impl_->machines[0].tm->getTargetTriple().str());
    optimize_module(*m, *impl_->machines[0].tm, opt.opt_level);
    llvm::raw_string_ostream os(ir);
    m->print(os, nullptr);
    return true;
}

} // namespace isf
