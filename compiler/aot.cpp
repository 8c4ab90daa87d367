// Ahead-of-time kernels: the JIT's module (build_kernels, optimize_module at the same level) compiled
// for a position-independent object file instead of the process, and beside the kernels the constant
// isf_aot_NAME, an isf_aot_surface.  One of the files (with codegen.cpp and jit.cpp) that include
// LLVM headers.
//
// What is the same as in the JIT: the IR, the optimisation pipeline and the rule that picks the
// non-optimising backend for big graphs (kFastCodegenNodes), so that both give the same doubles.  What
// differs: the relocation model (PIC, small code model, where the JIT is static with the large code
// model) and, with the default CPU, the instruction set (the x86-64 baseline instead of the host's).
// Neither changes a result: without fast-math flags LLVM neither contracts nor reassociates, and every
// libm and noise function is called, not inlined (tests/unit/aot_test.cpp compares the two bit by bit).
//
// The descriptor is added after optimisation, so that the optimiser sees exactly the JIT's module.
// Its LLVM type is built field by field after isf.h, and checked against the C struct's offsetof and
// sizeof under the target's data layout on every compile.
#include "aot.hpp"

#include "codegen.hpp"
#include "prune.hpp"

#include "isf/isf.h"

#include <llvm/ExecutionEngine/Orc/JITTargetMachineBuilder.h>
#include <llvm/IR/Constants.h>
#include <llvm/IR/DerivedTypes.h>
#include <llvm/IR/GlobalVariable.h>
#include <llvm/IR/Verifier.h>
#include <llvm/MC/TargetRegistry.h>
#include <llvm/Support/TargetSelect.h>
#include <llvm/Support/raw_ostream.h>
#include <llvm/Target/TargetOptions.h>
#include <llvm/TargetParser/Host.h>
#include <llvm/TargetParser/Triple.h>

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

namespace isf {

bool is_c_identifier(const std::string& s) {
    if (s.empty()) return false;
    auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
    if (!alpha(s[0])) return false;
    for (char c : s)
        if (!alpha(c) && !(c >= '0' && c <= '9')) return false;
    return true;
}

std::string aot_name_for(const std::string& path) {
    std::string base = path;
    size_t slash = base.find_last_of('/');
    if (slash != std::string::npos) base = base.substr(slash + 1);
    size_t dot = base.find_last_of('.');
    if (dot != std::string::npos && dot > 0) base = base.substr(0, dot);
    std::string name;
    for (char c : base) {
        bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
        name += ok ? c : '_';
    }
    if (name.empty()) return "surface";
    if (name[0] >= '0' && name[0] <= '9') name = "_" + name;
    return name;
}

namespace {

void init_targets() {
    static std::once_flag once;
    std::call_once(once, [] {
        llvm::InitializeNativeTarget();
        llvm::InitializeNativeTargetAsmPrinter();
    });
}

// The target: the process's triple, and the host's CPU and features (as the JIT detects them) or the
// architecture's baseline.
struct Target {
    std::string triple, cpu, features;
};

bool target_for(bool host_cpu, Target& t, std::string& err) {
    auto jtmb = llvm::orc::JITTargetMachineBuilder::detectHost();
    if (!jtmb) {
        err = "cannot detect the host target: " + llvm::toString(jtmb.takeError());
        return false;
    }
    t.triple = jtmb->getTargetTriple().str();
    if (host_cpu) {
        t.cpu = jtmb->getCPU();
        t.features = jtmb->getFeatures().getString();
    } else {
        t.cpu = jtmb->getTargetTriple().getArch() == llvm::Triple::x86_64 ? "x86-64" : "generic";
        t.features.clear();
    }
    return true;
}

std::unique_ptr<llvm::TargetMachine> make_target_machine(const Target& t, llvm::CodeGenOptLevel level, std::string& err) {
    std::string lerr;
    const llvm::Target* target = llvm::TargetRegistry::lookupTarget(t.triple, lerr);
    if (!target) {
        err = "no target for " + t.triple + ": " + lerr;
        return nullptr;
    }
    std::unique_ptr<llvm::TargetMachine> tm(target->createTargetMachine(
        t.triple, t.cpu, t.features, llvm::TargetOptions(), llvm::Reloc::PIC_, llvm::CodeModel::Small, level, false));
    if (!tm) err = "cannot create a target machine for " + t.triple + " (" + t.cpu + ")";
    return tm;
}

// The descriptor's types, field by field as in isf.h.
struct DescriptorTypes {
    llvm::StructType* scene = nullptr;
    llvm::StructType* surface = nullptr;
    llvm::StructType* prune = nullptr;
    llvm::StructType* choice = nullptr;
};

DescriptorTypes descriptor_types(llvm::LLVMContext& ctx) {
    llvm::Type* i32 = llvm::Type::getInt32Ty(ctx);
    llvm::Type* f64 = llvm::Type::getDoubleTy(ctx);
    llvm::Type* ptr = llvm::PointerType::get(ctx, 0);
    llvm::Type* v3 = llvm::ArrayType::get(f64, 3);
    DescriptorTypes t;
    t.scene = llvm::StructType::create(ctx,
                                       {
                                           v3, v3, v3, f64,       // eye, target, up, fov_deg
                                           v3, v3, v3,            // light_direction, light_color, albedo
                                           f64, f64, f64,         // ambient, specular, shininess
                                           i32, i32, v3,          // width, height, background
                                           i32, v3, f64,          // bounds, bounds_center, bounds_radius
                                           v3, v3,                // bounds_min, bounds_max
                                       },
                                       "struct.isf_scene");
    t.surface = llvm::StructType::create(ctx,
                                         {
                                             i32, i32,            // abi, nparams
                                             ptr, ptr,            // name, source
                                             ptr, ptr, ptr,       // point, raa, value
                                             ptr, ptr,            // param_names, param_defaults
                                             t.scene,             // scene
                                             ptr, ptr, ptr, ptr,  // point_spec, raa_spec, value_spec, prune
                                             ptr, ptr,            // raa_batch, raa_batch_spec
                                             i32,                 // lod
                                             ptr, ptr, ptr, ptr,  // point_batch, value_batch and their spec forms
                                         },
                                         "struct.isf_aot_surface");
    t.prune = llvm::StructType::create(ctx, {i32, i32, i32, ptr, ptr, i32, ptr, ptr}, "struct.isf_prune_info");
    t.choice = llvm::StructType::create(ctx, {i32, i32, i32}, "struct.isf_choice");
    return t;
}

// The LLVM layout of the descriptor against the C compiler's: "" or what differs.
std::string check_layout(const llvm::DataLayout& dl, const DescriptorTypes& t) {
    const size_t scene_offsets[] = {
        offsetof(isf_scene, eye),           offsetof(isf_scene, target),          offsetof(isf_scene, up),
        offsetof(isf_scene, fov_deg),       offsetof(isf_scene, light_direction), offsetof(isf_scene, light_color),
        offsetof(isf_scene, albedo),        offsetof(isf_scene, ambient),         offsetof(isf_scene, specular),
        offsetof(isf_scene, shininess),     offsetof(isf_scene, width),           offsetof(isf_scene, height),
        offsetof(isf_scene, background),    offsetof(isf_scene, bounds),          offsetof(isf_scene, bounds_center),
        offsetof(isf_scene, bounds_radius), offsetof(isf_scene, bounds_min),      offsetof(isf_scene, bounds_max),
    };
    const size_t surface_offsets[] = {
        offsetof(isf_aot_surface, abi),         offsetof(isf_aot_surface, nparams),
        offsetof(isf_aot_surface, name),        offsetof(isf_aot_surface, source),
        offsetof(isf_aot_surface, point),       offsetof(isf_aot_surface, raa),
        offsetof(isf_aot_surface, value),       offsetof(isf_aot_surface, param_names),
        offsetof(isf_aot_surface, param_defaults), offsetof(isf_aot_surface, scene),
        offsetof(isf_aot_surface, point_spec),  offsetof(isf_aot_surface, raa_spec),
        offsetof(isf_aot_surface, value_spec),  offsetof(isf_aot_surface, prune),
        offsetof(isf_aot_surface, raa_batch),   offsetof(isf_aot_surface, raa_batch_spec),
        offsetof(isf_aot_surface, lod),
        offsetof(isf_aot_surface, point_batch), offsetof(isf_aot_surface, value_batch),
        offsetof(isf_aot_surface, point_batch_spec), offsetof(isf_aot_surface, value_batch_spec),
    };
    const size_t prune_offsets[] = {
        offsetof(isf_prune_info, nodes),    offsetof(isf_prune_info, output), offsetof(isf_prune_info, nchoices),
        offsetof(isf_prune_info, args),     offsetof(isf_prune_info, choices),
        offsetof(isf_prune_info, nsegments), offsetof(isf_prune_info, segment_guard),
        offsetof(isf_prune_info, segment_start),
    };
    const size_t choice_offsets[] = {offsetof(isf_choice, node), offsetof(isf_choice, left), offsetof(isf_choice, right)};
    auto check = [&](llvm::StructType* ty, const size_t* offsets, size_t n, size_t size, const char* what) -> std::string {
        const llvm::StructLayout* sl = dl.getStructLayout(ty);
        if (ty->getNumElements() != n) return std::string(what) + ": the number of fields differs";
        for (size_t i = 0; i < n; i++)
            if (sl->getElementOffset(unsigned(i)) != offsets[i])
                return std::string(what) + ": field " + std::to_string(i) + " is at " +
                       std::to_string(sl->getElementOffset(unsigned(i))) + ", not " + std::to_string(offsets[i]);
        if (sl->getSizeInBytes() != size)
            return std::string(what) + ": its size is " + std::to_string(sl->getSizeInBytes()) + ", not " + std::to_string(size);
        return "";
    };
    std::string e = check(t.scene, scene_offsets, std::size(scene_offsets), sizeof(isf_scene), "isf_scene");
    if (e.empty())
        e = check(t.surface, surface_offsets, std::size(surface_offsets), sizeof(isf_aot_surface), "isf_aot_surface");
    if (e.empty()) e = check(t.prune, prune_offsets, std::size(prune_offsets), sizeof(isf_prune_info), "isf_prune_info");
    if (e.empty()) e = check(t.choice, choice_offsets, std::size(choice_offsets), sizeof(isf_choice), "isf_choice");
    return e;
}

// A private constant string (NUL-terminated), as a C compiler makes one.
llvm::Constant* string_constant(llvm::Module& m, const std::string& s) {
    llvm::Constant* init = llvm::ConstantDataArray::getString(m.getContext(), s, true);
    auto* gv = new llvm::GlobalVariable(m, init->getType(), true, llvm::GlobalValue::PrivateLinkage, init, ".str");
    gv->setUnnamedAddr(llvm::GlobalValue::UnnamedAddr::Global);
    gv->setAlignment(llvm::Align(1));
    return gv;
}

void add_descriptor(llvm::Module& m, const DescriptorTypes& t, const Graph& g, const Scene& sc, const AotOptions& opt,
                    const KernelNames& names, const PruneTable& prune) {
    llvm::LLVMContext& ctx = m.getContext();
    llvm::Type* i32 = llvm::Type::getInt32Ty(ctx);
    llvm::Type* f64 = llvm::Type::getDoubleTy(ctx);
    llvm::PointerType* ptr = llvm::PointerType::get(ctx, 0);
    auto u32 = [&](uint64_t v) { return llvm::ConstantInt::get(i32, v); };
    auto dbl = [&](double v) { return llvm::ConstantFP::get(f64, v); };
    auto vec3 = [&](const Vec3d& v) {
        return llvm::ConstantArray::get(llvm::ArrayType::get(f64, 3), {dbl(v[0]), dbl(v[1]), dbl(v[2])});
    };

    // the params: names (one more element: NULL) and defaults (one more: 0, so never empty)
    size_t n = g.params.size();
    std::vector<llvm::Constant*> pnames, pdefaults;
    for (const ParamInfo& p : g.params) {
        pnames.push_back(string_constant(m, p.name));
        pdefaults.push_back(dbl(p.value));
    }
    pnames.push_back(llvm::ConstantPointerNull::get(ptr));
    pdefaults.push_back(dbl(0));
    auto private_array = [&](llvm::Type* elem, const std::vector<llvm::Constant*>& v, const char* name) {
        auto* ty = llvm::ArrayType::get(elem, v.size());
        auto* gv = new llvm::GlobalVariable(m, ty, true, llvm::GlobalValue::PrivateLinkage, llvm::ConstantArray::get(ty, v),
                                            "isf_aot_" + opt.name + name);
        gv->setAlignment(llvm::Align(8));
        return gv;
    };
    llvm::Constant* names_array = private_array(ptr, pnames, ".param_names");
    llvm::Constant* defaults_array = private_array(f64, pdefaults, ".param_defaults");

    int bounds = sc.bounds == Scene::Bounds::Sphere ? ISF_BOUNDS_SPHERE
                 : sc.bounds == Scene::Bounds::Box  ? ISF_BOUNDS_BOX
                                                    : ISF_BOUNDS_NONE;
    llvm::Constant* scene = llvm::ConstantStruct::get(
        t.scene, {vec3(sc.eye), vec3(sc.target), vec3(sc.up), dbl(sc.fov_deg), vec3(sc.light_dir), vec3(sc.light_color),
                  vec3(sc.albedo), dbl(sc.ambient), dbl(sc.specular), dbl(sc.shininess), u32(uint32_t(sc.width)),
                  u32(uint32_t(sc.height)), vec3(sc.background), u32(uint32_t(bounds)), vec3(sc.bounds_center),
                  dbl(sc.bounds_radius), vec3(sc.bounds_min), vec3(sc.bounds_max)});
    // the specialised kernels and the graph's choices, when it has some
    llvm::Constant* null = llvm::ConstantPointerNull::get(ptr);
    llvm::Constant *point_spec = null, *raa_spec = null, *value_spec = null, *prune_info = null, *raa_batch_spec = null;
    llvm::Constant *point_batch_spec = null, *value_batch_spec = null;
    if (!prune.empty() && !names.raa_spec.empty()) {
        point_batch_spec = m.getFunction(names.point_batch_spec);
        value_batch_spec = m.getFunction(names.value_batch_spec);
        point_spec = m.getFunction(names.point_spec);
        raa_spec = m.getFunction(names.raa_spec);
        value_spec = m.getFunction(names.value_spec);
        if (!names.raa_batch_spec.empty()) raa_batch_spec = m.getFunction(names.raa_batch_spec);
        std::vector<llvm::Constant*> args, choices;
        for (uint32_t a : prune.args) args.push_back(u32(a));
        for (const isf_choice& c : prune.choices)
            choices.push_back(llvm::ConstantStruct::get(t.choice, {u32(c.node), u32(c.left), u32(c.right)}));
        llvm::Constant* args_array = private_array(i32, args, ".prune_args");
        llvm::Constant* choices_array = private_array(t.choice, choices, ".prune_choices");
        std::vector<llvm::Constant*> segs;
        for (uint32_t g : prune.seg_guard) segs.push_back(u32(g));
        llvm::Constant* segs_array = private_array(i32, segs, ".prune_segments");
        std::vector<llvm::Constant*> starts;
        for (uint32_t a : prune.seg_start) starts.push_back(u32(a));
        llvm::Constant* starts_array = private_array(i32, starts, ".prune_segment_starts");
        llvm::Constant* info = llvm::ConstantStruct::get(
            t.prune, {u32(prune.choice_of.size()), u32(prune.output), u32(prune.choices.size()), args_array, choices_array,
                      u32(uint32_t(prune.seg_guard.size())), segs_array, starts_array});
        auto* gv = new llvm::GlobalVariable(m, t.prune, true, llvm::GlobalValue::PrivateLinkage, info,
                                            "isf_aot_" + opt.name + ".prune");
        gv->setAlignment(llvm::Align(8));
        prune_info = gv;
    }
    llvm::Constant* desc = llvm::ConstantStruct::get(
        t.surface, {u32(ISF_AOT_ABI), u32(n), string_constant(m, opt.name), string_constant(m, opt.source),
                    m.getFunction(names.point), m.getFunction(names.raa), m.getFunction(names.value), names_array,
                    defaults_array, scene, point_spec, raa_spec, value_spec, prune_info,
                    names.raa_batch.empty() ? null : static_cast<llvm::Constant*>(m.getFunction(names.raa_batch)),
                    raa_batch_spec, u32(g.lod_params ? 1 : 0), m.getFunction(names.point_batch),
                    m.getFunction(names.value_batch), point_batch_spec, value_batch_spec});
    auto* gv = new llvm::GlobalVariable(m, t.surface, true, llvm::GlobalValue::ExternalLinkage, desc, "isf_aot_" + opt.name);
    gv->setAlignment(llvm::Align(8));
}

} // namespace

bool compile_aot(const Graph& g, const Scene& scene, const AotOptions& opt, std::string& object, std::string& err) {
    if (!is_c_identifier(opt.name)) {
        err = "internal error: '" + opt.name + "' is not a C identifier";
        return false;
    }
    if (g.outputs.empty()) {
        err = "internal error: the graph has no output";
        return false;
    }
    init_targets();
    Target target;
    if (!target_for(opt.host_cpu, target, err)) return false;
    auto tm = make_target_machine(target, llvm::CodeGenOptLevel::Default, err);
    if (!tm) return false;
    auto tm_fast = make_target_machine(target, llvm::CodeGenOptLevel::None, err);
    if (!tm_fast) return false;

    const std::string prefix = "isf_aot_" + opt.name;
    KernelNames names{prefix + "_point", prefix + "_raa", prefix + "_value", {}, {}, {}, prefix + "_raa_batch", {},
                      prefix + "_point_batch", prefix + "_value_batch", {}, {}};
    if (raa_batch_slots(g) > kMaxBatchSlots) names.raa_batch.clear();
    PruneTable prune = prune_table(g);
    if (!prune.empty())
        names.point_spec = prefix + "_point_spec", names.raa_spec = prefix + "_raa_spec", names.value_spec = prefix + "_value_spec",
        names.raa_batch_spec = names.raa_batch.empty() ? "" : prefix + "_raa_batch_spec",
        names.point_batch_spec = prefix + "_point_batch_spec", names.value_batch_spec = prefix + "_value_batch_spec";
    llvm::LLVMContext ctx;
    auto m = build_kernels(ctx, g, names, err, &prune);
    if (!m) return false;
    m->setDataLayout(tm->createDataLayout());
    m->setTargetTriple(target.triple);
    optimize_module(*m, *tm, opt.opt_level);

    DescriptorTypes types = descriptor_types(ctx);
    std::string layout = check_layout(m->getDataLayout(), types);
    if (!layout.empty()) {
        err = "internal error: the descriptor's layout differs from isf.h's (" + layout + ")";
        return false;
    }
    add_descriptor(*m, types, g, scene, opt, names, prune);
    m->setPICLevel(llvm::PICLevel::BigPIC);
    std::string verr;
    llvm::raw_string_ostream os(verr);
    if (llvm::verifyModule(*m, &os)) {
        err = "internal error: invalid module: " + os.str();
        return false;
    }

    llvm::SmallVector<char, 0> obj;
    llvm::TargetMachine& backend = g.size() > kFastCodegenNodes ? *tm_fast : *tm;
    if (!emit_object(*m, backend, obj, err)) return false;
    object.assign(obj.data(), obj.size());
    return true;
}

} // namespace isf
