// Code generation.
//
// Point kernel: straight-line code over doubles; each node gets its value and the three components of
// its gradient (forward mode), where a component the node cannot have (gradient_deps) is a structural
// zero that emits nothing.  The formulas are those of the interpreter (interp.cpp), operation for
// operation, so both give the same doubles.  libm functions are called with `nobuiltin`, so LLVM
// neither folds nor rewrites them (pow(x, 0.5) stays pow): the kernel computes what the reference says.
//
// rAA kernel: each node is a call of its rule in runtime/raa.c, compiled natively into the runtime
// (the JIT resolves isf_raa_* to it; an ahead-of-time kernel links the runtime library), on a 56-byte
// value (the affine form and its hull) in a stack slot.  How the rules stay conservative under rounding is written in raa.c; the
// kernel itself only moves values between the calls.  (Inlining the rules, from LLVM bitcode of raa.c,
// was measured: kernels no faster, compiles 10-15 times slower; see BENCHMARKS.md.)
#include "codegen.hpp"

#include "prune.hpp"
#include "raa_form.hpp"

#include "isf/raa.h"

#include <llvm/IR/IRBuilder.h>
#include <llvm/IR/LegacyPassManager.h>
#include <llvm/IR/Verifier.h>
#include <llvm/Passes/PassBuilder.h>
#include <llvm/Transforms/InstCombine/InstCombine.h>
#include <llvm/Support/MemoryBuffer.h>
#include <llvm/Support/raw_ostream.h>

#include <algorithm>
#include <array>
#include <map>
#include <cfloat>
#include <cmath>

namespace isf {

namespace {

// libm functions whose calls must stay calls (bitwise agreement with the interpreter).
constexpr const char* kLibm[] = {"pow", "exp", "log", "sin", "cos"};

// LodDepth's stretch (graph.hpp's lod_stretch): value, times |params[d - 1]| where d > 0.
llvm::Value* lod_stretch_ir(llvm::IRBuilder<>& b, const Node& nd, llvm::Value* params) {
    llvm::Type* dbl = b.getDoubleTy();
    llvm::Value* s = llvm::ConstantFP::get(dbl, nd.value);
    if (!nd.d) return s;
    llvm::Value* p = b.CreateLoad(dbl, b.CreateConstGEP1_32(dbl, params, nd.d - 1));
    return b.CreateFMul(s, b.CreateUnaryIntrinsic(llvm::Intrinsic::fabs, p));
}

// Stack slots for the nodes' values, reused by liveness: node i's slot is (*plan)[i]; a slot is free
// again once the last node that reads it is done.  Returns how many slots.  The plan also holds for a
// subset of the nodes computed in order (a specialisation's): a node that is computed reads only
// values that are, and no later than the whole graph's last reader.
static size_t slot_plan(const Graph& g, std::vector<uint32_t>* plan) {
    size_t n = g.size();
    std::vector<uint32_t> last(n, 0), slot(n, 0), free;
    for (uint32_t i = 0; i < n; i++)
        for (int k = 0; k < op_arity(g.nodes[i].op); k++) last[arg(g.nodes[i], k)] = i;
    if (!g.outputs.empty()) last[g.outputs[0]] = uint32_t(n); // (read at the end)
    uint32_t count = 0;
    for (uint32_t i = 0; i < n; i++) {
        const Node& nd = g.nodes[i];
        if (free.empty()) free.push_back(count++);
        slot[i] = free.back();
        free.pop_back();
        int ar = op_arity(nd.op);
        for (int k = 0; k < ar; k++) {
            uint32_t a = arg(nd, k);
            bool dup = false;
            for (int j = 0; j < k; j++) dup |= arg(nd, j) == a;
            if (!dup && last[a] == i) free.push_back(slot[a]);
        }
        if (last[i] == 0 && (g.outputs.empty() || i != g.outputs[0])) free.push_back(slot[i]); // (read by nothing)
    }
    if (plan) *plan = std::move(slot);
    return count;
}

// The nodes that may stand in for the output under a specialisation (isf_spec.out): the operands of the
// output where it is a choice, theirs where they are, and so on.  Each ends its segment (its guard is
// itself, as an operand of a choice, and a node's guard is never an earlier node: prune.cpp), so a
// loop form that stops after its segment (isf_prune_cut) finds it in its slot: a later segment reads
// it, and no node after it in its own segment takes the slot.
static std::vector<uint32_t> standins(const Graph& g, const PruneTable& pt) {
    std::vector<uint32_t> out;
    if (g.outputs.empty()) return out;
    std::vector<uint8_t> seen(g.size(), 0);
    std::vector<uint32_t> todo{g.outputs[0]};
    seen[g.outputs[0]] = 1;
    while (!todo.empty()) {
        uint32_t i = todo.back();
        todo.pop_back();
        int j = pt.choice_of[i];
        if (j < 0) continue;
        for (uint32_t o : {pt.choices[size_t(j)].left, pt.choices[size_t(j)].right})
            if (!seen[o]) {
                seen[o] = 1;
                out.push_back(o);
                todo.push_back(o);
            }
    }
    std::sort(out.begin(), out.end());
    return out;
}

// The slots of node nd's first three operands (null past its arity): the rAA kernels' arguments.
static std::array<llvm::Value*, 3> operand_slots(const Node& nd, const std::vector<llvm::Value*>& slot) {
    int ar = op_arity(nd.op);
    return {ar > 0 ? slot[nd.a] : nullptr, ar > 1 ? slot[nd.b] : nullptr, ar > 2 ? slot[nd.c] : nullptr};
}

// The exit of a loop form whose nodes all write stack slots (the rAA kernels): copies `bytes` to out
// from the slot of the node `at` names (a switch on it, a case per slot that a stand-in in ins has; any
// other node, the output's).  Leaves the builder after the copy.
static void copy_standin(llvm::IRBuilder<>& b, llvm::Function* fn, llvm::Value* at, llvm::Value* out,
                         const std::vector<uint32_t>& ins, const std::vector<llvm::Value*>& slot, uint32_t output,
                         uint64_t bytes) {
    llvm::LLVMContext& ctx = fn->getContext();
    auto* done = llvm::BasicBlock::Create(ctx, "out.done", fn);
    auto* dflt = llvm::BasicBlock::Create(ctx, "out.output", fn);
    llvm::SwitchInst* sw = b.CreateSwitch(at, dflt, unsigned(ins.size()));
    auto copy_from = [&](llvm::Value* from) {
        b.CreateMemCpy(out, llvm::MaybeAlign(8), from, llvm::MaybeAlign(8), bytes);
        b.CreateBr(done);
    };
    std::map<llvm::Value*, llvm::BasicBlock*> by_slot;
    for (uint32_t o : ins) {
        llvm::BasicBlock*& bb = by_slot[slot[o]];
        if (!bb) {
            bb = llvm::BasicBlock::Create(ctx, "out.slot", fn);
            b.SetInsertPoint(bb);
            copy_from(slot[o]);
        }
        sw->addCase(b.getInt32(o), bb);
    }
    b.SetInsertPoint(dflt);
    copy_from(slot[output]);
    b.SetInsertPoint(done);
}

// isf_spec (isf/kernel.h): choice, live, segs, nsegs, out.
llvm::StructType* spec_type(llvm::IRBuilder<>& b) {
    llvm::Type* ptr = b.getPtrTy();
    return llvm::StructType::get(b.getContext(), {ptr, ptr, ptr, b.getInt32Ty(), b.getInt32Ty()});
}
// isf_spec_lanes (isf/kernel.h): ISF_LANES choice pointers, live, segs, nsegs, out.
llvm::StructType* spec_lanes_type(llvm::IRBuilder<>& b) {
    llvm::Type* ptr = b.getPtrTy();
    return llvm::StructType::get(b.getContext(), {llvm::ArrayType::get(ptr, ISF_LANES), ptr, ptr, b.getInt32Ty(), b.getInt32Ty()});
}
// The fields isf_spec and isf_spec_lanes keep at the same places, after the choices.
enum SpecField : unsigned { kSpecLive = 1, kSpecSegs = 2, kSpecNsegs = 3, kSpecOut = 4 };
// Field f of *spec, a struct of type ty (spec_type or spec_lanes_type).
llvm::Value* spec_field(llvm::IRBuilder<>& b, llvm::StructType* ty, llvm::Value* spec, SpecField f) {
    return b.CreateLoad(ty->getElementType(f), b.CreateStructGEP(ty, spec, f));
}

// The loop over the segments a specialisation lists (segs[0 .. nsegs - 1]: isf_spec.segs, or
// isf_spec_lanes.segs) of the specialised kernels: per listed segment a jump (a switch on its number)
// to its block, which emit(q, first node, end) fills; the segments not listed are not looked at.
// Leaves the builder at the exit.
template <class Emit>
void segment_loop(llvm::IRBuilder<>& b, llvm::Function* fn, const PruneTable& pt, size_t nodes, llvm::Value* segs,
                  llvm::Value* nsegs, Emit emit) {
    llvm::LLVMContext& ctx = fn->getContext();
    llvm::Type* i32 = b.getInt32Ty();
    llvm::Value* at = b.CreateAlloca(i32, nullptr, "at");
    b.CreateStore(b.getInt32(0), at);
    auto* head = llvm::BasicBlock::Create(ctx, "seg.head", fn);
    auto* go = llvm::BasicBlock::Create(ctx, "seg.go", fn);
    auto* latch = llvm::BasicBlock::Create(ctx, "seg.latch", fn);
    auto* exit = llvm::BasicBlock::Create(ctx, "seg.done", fn);
    b.CreateBr(head);
    b.SetInsertPoint(head);
    llvm::Value* k = b.CreateLoad(i32, at);
    b.CreateCondBr(b.CreateICmpULT(k, nsegs), go, exit);
    b.SetInsertPoint(go);
    llvm::Value* seg = b.CreateLoad(i32, b.CreateInBoundsGEP(i32, segs, k));
    size_t nseg = pt.seg_start.size();
    llvm::SwitchInst* sw = b.CreateSwitch(seg, latch, unsigned(nseg));
    for (size_t q = 0; q < nseg; q++) {
        auto* body = llvm::BasicBlock::Create(ctx, "seg" + std::to_string(q), fn);
        sw->addCase(b.getInt32(uint32_t(q)), body);
        b.SetInsertPoint(body);
        emit(uint32_t(q), pt.seg_start[q], q + 1 < nseg ? pt.seg_start[q + 1] : uint32_t(nodes));
        b.CreateBr(latch);
    }
    b.SetInsertPoint(latch);
    b.CreateStore(b.CreateAdd(b.CreateLoad(i32, at), b.getInt32(1)), at);
    b.CreateBr(head);
    b.SetInsertPoint(exit);
}

class PointGen {
  public:
    // lanes: 1 for the kernels of one point (isf_point_fn, isf_value_fn and their specialised forms),
    // ISF_POINT_LANES for the batched ones (isf_point_batch_fn, isf_value_batch_fn: every value a
    // vector of that many doubles, a lane a point; the same operations lane by lane, so the same doubles).
    PointGen(llvm::Module& m, const Graph& g, int spec_loop = -1, unsigned lanes = 1)
        : m_(m), ctx_(m.getContext()), b_(ctx_), g_(g), deps_(gradient_deps(g)), spec_loop_(spec_loop), W_(lanes) {}

    // The point kernel (isf_point_fn), or with a table its specialised form (isf_point_spec_fn: the spec
    // is the third argument).
    void build(const std::string& name, const PruneTable* pt = nullptr) {
        llvm::Type* dbl = b_.getDoubleTy();
        llvm::Type* ptr = b_.getPtrTy();
        auto* fty = pt ? llvm::FunctionType::get(b_.getVoidTy(), {ptr, ptr, ptr, ptr}, false)
                       : llvm::FunctionType::get(b_.getVoidTy(), {ptr, ptr, ptr}, false);
        fn_ = llvm::Function::Create(fty, llvm::Function::ExternalLinkage, name, m_);
        fn_->addFnAttr(llvm::Attribute::NoUnwind);
        for (auto& a : fn_->args()) a.addAttr(llvm::Attribute::NoAlias);
        llvm::Value* p = fn_->getArg(0);
        llvm::Value* params = fn_->getArg(1);
        llvm::Value* out = fn_->getArg(pt ? 3 : 2);
        b_.SetInsertPoint(llvm::BasicBlock::Create(ctx_, "entry", fn_));
        slot_ty_ = llvm::ArrayType::get(vt(), 4);
        body(pt, p, params, [&] {
            uint32_t o = g_.outputs[0];
            // (batched: out[k * lanes + lane], component k of each lane's point)
            b_.CreateAlignedStore(val_[o], b_.CreateConstGEP1_32(dbl, out, 0), llvm::Align(8));
            for (int k = 0; k < 3; k++) {
                llvm::Value* d = grad_[o][k] ? grad_[o][k] : c(0.0);
                b_.CreateAlignedStore(d, b_.CreateConstGEP1_32(dbl, out, unsigned(1 + k) * W_), llvm::Align(8));
            }
            b_.CreateRetVoid();
        });
    }

    // The value kernel: the same code without the gradient (isf_value_fn; with a table isf_value_spec_fn).
    // Batched (lanes > 1): isf_value_batch_fn, or with a table isf_value_batch_spec_fn, the values
    // stored to the last argument.
    void build_value(const std::string& name, const PruneTable* pt = nullptr) {
        llvm::Type* dbl = b_.getDoubleTy();
        llvm::Type* ptr = b_.getPtrTy();
        std::vector<llvm::Type*> args{ptr, ptr};
        if (pt) args.push_back(ptr);
        if (W_ > 1) args.push_back(ptr);
        auto* fty = llvm::FunctionType::get(W_ > 1 ? b_.getVoidTy() : dbl, args, false);
        fn_ = llvm::Function::Create(fty, llvm::Function::ExternalLinkage, name, m_);
        fn_->addFnAttr(llvm::Attribute::NoUnwind);
        for (auto& a : fn_->args()) a.addAttr(llvm::Attribute::NoAlias);
        b_.SetInsertPoint(llvm::BasicBlock::Create(ctx_, "entry", fn_));
        std::vector<uint8_t> saved = deps_;
        deps_.assign(g_.size(), 0); // no gradient component at all
        slot_ty_ = vt();
        body(pt, fn_->getArg(0), fn_->getArg(1), [&] {
            if (W_ == 1) {
                b_.CreateRet(val_[g_.outputs[0]]);
                return;
            }
            b_.CreateAlignedStore(val_[g_.outputs[0]], fn_->getArg(unsigned(args.size() - 1)), llvm::Align(8));
            b_.CreateRetVoid();
        });
        deps_ = std::move(saved);
    }

  private:
    llvm::Module& m_;
    llvm::LLVMContext& ctx_;
    llvm::IRBuilder<> b_;
    const Graph& g_;
    std::vector<uint8_t> deps_;
    int spec_loop_ = -1;
    unsigned W_ = 1; // lanes: a value is a double, or a vector of W_ doubles (a point a lane)
    llvm::Function* fn_ = nullptr;
    std::vector<llvm::Value*> val_;
    std::vector<std::array<llvm::Value*, 3>> grad_;
    std::vector<std::array<llvm::Value*, 3>> ngrad_; // a noise node's gradient with respect to its arguments
    uint32_t node_index_ = 0;
    const PruneTable* pt_ = nullptr;     // specialised kernel: the graph's choices
    llvm::Value* choice_ = nullptr;      // spec->choice (the straight-line form)
    llvm::Value* live_ = nullptr;        // spec->live (the straight-line form)

    // A value's type: a double, or W_ of them; a truth value's; a constant (splat across the lanes).
    llvm::Type* vt() { return W_ > 1 ? static_cast<llvm::Type*>(llvm::FixedVectorType::get(b_.getDoubleTy(), W_)) : b_.getDoubleTy(); }
    llvm::Type* bt() { return W_ > 1 ? static_cast<llvm::Type*>(llvm::FixedVectorType::get(b_.getInt1Ty(), W_)) : b_.getInt1Ty(); }
    llvm::Value* c(double v) { return llvm::ConstantFP::get(vt(), v); }
    llvm::Value* cd(double v) { return llvm::ConstantFP::get(b_.getDoubleTy(), v); } // (a double, for calls)
    llvm::Value* splat(llvm::Value* x) { return W_ > 1 ? b_.CreateVectorSplat(W_, x) : x; }
    // f applied lane by lane (a call per lane: libm and the noises have no vector form), f(scalars) -> a double.
    template <class F> llvm::Value* per_lane(F f, std::initializer_list<llvm::Value*> xs) {
        if (W_ == 1) return f(std::vector<llvm::Value*>(xs));
        llvm::Value* r = llvm::PoisonValue::get(vt());
        for (unsigned l = 0; l < W_; l++) {
            std::vector<llvm::Value*> ls;
            for (llvm::Value* x : xs) ls.push_back(b_.CreateExtractElement(x, uint64_t(l)));
            r = b_.CreateInsertElement(r, f(ls), uint64_t(l));
        }
        return r;
    }

    // The kernel's code from the entry block on, finish() after it (the stores and the return).  With a
    // table, a specialised form: straight-line code testing each segment (below), or the loop over the
    // specialisation's segments (build_segments).  The loop costs a jump per segment it lists, the
    // straight line a test per segment of the graph: a kernel of more than kFastCodegenSpecNodes nodes
    // (compiled by the backend that does not optimise) is the loop, a smaller one the straight line,
    // which the optimising backend makes faster.  (Both in one kernel, the loop where few segments are
    // listed, was measured: the colonnade's compile 0.5 s slower for a render 6 % sooner.  The renderer
    // instead calls the plain kernel, the same doubles, where a specialisation lists many: cells.c.)
    template <class Finish> void body(const PruneTable* pt, llvm::Value* p, llvm::Value* params, Finish finish) {
        auto reset = [&] {
            size_t n = g_.size();
            val_.assign(n, nullptr);
            grad_.assign(n, {nullptr, nullptr, nullptr});
            ngrad_.assign(n, {nullptr, nullptr, nullptr});
        };
        auto straight = [&] {
            reset();
            load_spec(pt, pt ? fn_->getArg(2) : nullptr);
            for (uint32_t i = 0; i < g_.size(); i++) emit_node(i, p, params);
            if (pt_) close_run();
            finish();
        };
        auto loop = [&] {
            reset();
            build_segments(*pt, fn_->getArg(2), p, params);
            finish();
        };
        bool use_loop = pt && (spec_loop_ >= 0 ? spec_loop_ == 1 : g_.size() > kFastCodegenSpecNodes);
        if (use_loop) return loop();
        straight();
    }

    // The loop form: over the specialisation's segments (spec->segs, in order), a jump to each (a switch
    // on its number, segment_loop) that computes the segment's nodes, as the one-cell rAA kernel does;
    // the segments it does not list are not looked at, so the cost follows the live part of the graph.
    // A segment's values stay in registers; those that a later segment (or the output) reads go through
    // stack slots reused by liveness (slot_plan; a slot holds the value and the gradient components the
    // node has), read and written as volatile: promoted to registers, they became values carried around
    // the loop (the colonnade's kernel: 36 us a call, 10 s to compile).  Each node is the plain kernel's
    // code, and a decided choice is its kept operand: the same doubles, and the same gradient, as the
    // full select where it decides.  A decided choice still reads its other operand's slot, which may
    // hold anything: only the select's unchosen arm sees it.
    llvm::Type* slot_ty_ = nullptr;     // [4 x double] (value and gradient), or double (value kernel)
    std::vector<uint32_t> last_use_;    // per node: its last user (the output: past the end)
    std::vector<uint32_t> plan_;        // per node: its slot number
    std::vector<uint32_t> seg_of_;      // per node: its segment
    std::vector<uint32_t> loaded_in_;   // per node: the segment whose block last loaded it
    std::vector<llvm::Value*> dslot_, bslot_; // per slot number: the double and the boolean alloca
    uint32_t cur_seg_ = 0;

    llvm::Value* spec_arg_ = nullptr;   // the loop form: the specialisation (pick_choice)
    void build_segments(const PruneTable& pt, llvm::Value* spec, llvm::Value* p, llvm::Value* params) {
        pt_ = &pt;
        spec_arg_ = spec; // (choice_ stays null: pick_choice loads spec->choice in each segment)
        size_t n = g_.size();
        find_last_uses();
        std::vector<uint32_t> ins = standins(g_, pt);
        size_t nslots = slot_plan(g_, &plan_);
        dslot_.assign(nslots, nullptr);
        bslot_.assign(nslots, nullptr);
        size_t nseg = pt.seg_start.size();
        seg_of_.assign(n, 0);
        for (size_t q = 0; q < nseg; q++) {
            uint32_t end = q + 1 < nseg ? pt.seg_start[q + 1] : uint32_t(n);
            for (uint32_t i = pt.seg_start[q]; i < end; i++) seg_of_[i] = uint32_t(q);
        }
        loaded_in_.assign(n, UINT32_MAX);
        llvm::StructType* st = spec_type(b_);
        segment_loop(b_, fn_, pt, n, spec_field(b_, st, spec, kSpecSegs), spec_field(b_, st, spec, kSpecNsegs),
                     [&](uint32_t q, uint32_t begin, uint32_t end) {
            cur_seg_ = q;
            for (uint32_t i = begin; i < end; i++) seg_node(i, end, p, params);
        });
        cur_seg_ = uint32_t(nseg); // (the exit: every value comes from its slot)
        read_standin(spec, ins);
    }

    // The exit of the loop form: the surface's value and gradient from the slot of spec->out (a switch
    // on it, a case per stand-in), into the output's val_ and grad_.
    void read_standin(llvm::Value* spec, const std::vector<uint32_t>& ins) {
        uint32_t o = g_.outputs[0];
        llvm::Type* dbl = vt();
        llvm::Value* at = spec_field(b_, spec_type(b_), spec, kSpecOut);
        auto* done = llvm::BasicBlock::Create(ctx_, "out.done", fn_);
        auto* dflt = llvm::BasicBlock::Create(ctx_, "out.output", fn_);
        llvm::SwitchInst* sw = b_.CreateSwitch(at, dflt, unsigned(ins.size()));
        bool grads = slot_ty_->isArrayTy();
        std::vector<std::pair<llvm::BasicBlock*, std::array<llvm::Value*, 4>>> in; // the switch's cases
        // (a component is read from the slot even where it is a constant, as avail does: the stand-ins
        // that share a case share its loads)
        auto component = [&](uint32_t a, int k, llvm::Value* s) -> llvm::Value* {
            if (!grad_[a][k]) return c(0.0);
            return b_.CreateLoad(dbl, b_.CreateConstGEP2_32(slot_ty_, s, 0, unsigned(1 + k)), true);
        };
        std::map<std::pair<uint32_t, int>, llvm::BasicBlock*> by_slot; // (slot, gradient mask) -> its case
        for (uint32_t a : ins) {
            if (!val_[a] || val_[a]->getType() != vt()) continue; // (cannot be: the output is a double)
            int mask = 0;
            for (int k = 0; k < 3; k++) mask |= grad_[a][k] ? 1 << k : 0;
            bool constant = is_constant(a);
            llvm::BasicBlock*& bb = by_slot[{constant ? UINT32_MAX - a : plan_[a], constant ? -1 : mask}];
            if (!bb) {
                bb = llvm::BasicBlock::Create(ctx_, "out.slot", fn_);
                b_.SetInsertPoint(bb);
                std::array<llvm::Value*, 4> v{};
                llvm::Value* s = constant ? nullptr : slot(a);
                if (constant) v[0] = val_[a];
                else v[0] = grads ? b_.CreateLoad(dbl, b_.CreateConstGEP2_32(slot_ty_, s, 0, 0), true) : b_.CreateLoad(dbl, s, true);
                for (int k = 0; k < 3 && grads; k++) v[size_t(1 + k)] = constant ? (grad_[a][k] ? grad_[a][k] : c(0.0)) : component(a, k, s);
                b_.CreateBr(done);
                in.push_back({bb, v});
            }
            sw->addCase(b_.getInt32(a), bb);
        }
        b_.SetInsertPoint(dflt);
        avail(o);
        {
            std::array<llvm::Value*, 4> v{val_[o]};
            for (int k = 0; k < 3 && grads; k++) v[size_t(1 + k)] = grad_[o][k] ? grad_[o][k] : c(0.0);
            b_.CreateBr(done);
            in.push_back({b_.GetInsertBlock(), v});
        }
        b_.SetInsertPoint(done);
        auto merge = [&](size_t q) {
            llvm::PHINode* phi = b_.CreatePHI(dbl, unsigned(in.size()));
            for (auto& [bb, v] : in) phi->addIncoming(v[q], bb);
            return phi;
        };
        val_[o] = merge(0);
        for (int k = 0; k < 3 && grads; k++)
            if (grad_[o][k]) grad_[o][k] = merge(size_t(1 + k)); // (a stand-in has no component the output lacks)
    }

    bool is_constant(uint32_t i) const {
        if (!llvm::isa<llvm::Constant>(val_[i])) return false;
        for (int k = 0; k < 3; k++)
            if (grad_[i][k] && !llvm::isa<llvm::Constant>(grad_[i][k])) return false;
        return true;
    }
    llvm::Value* slot(uint32_t i) {
        bool boolean = val_[i]->getType() == bt();
        llvm::Value*& v = (boolean ? bslot_ : dslot_)[plan_[i]];
        if (!v) {
            llvm::IRBuilder<> eb(&fn_->getEntryBlock(), fn_->getEntryBlock().begin());
            v = eb.CreateAlloca(boolean ? bt() : slot_ty_, nullptr, "v");
        }
        return v;
    }
    // Node a's value and gradient usable in the current segment's block: its own, or loaded from its slot.
    void avail(uint32_t a) {
        if (seg_of_[a] == cur_seg_ || loaded_in_[a] == cur_seg_ || is_constant(a)) return;
        llvm::Value* s = slot(a);
        llvm::Type* t = val_[a]->getType();
        if (t == bt() || !slot_ty_->isArrayTy()) {
            val_[a] = b_.CreateLoad(t, s, true);
        } else {
            llvm::Type* dbl = vt();
            val_[a] = b_.CreateLoad(dbl, b_.CreateConstGEP2_32(slot_ty_, s, 0, 0), true);
            for (int k = 0; k < 3; k++)
                if (grad_[a][k]) grad_[a][k] = b_.CreateLoad(dbl, b_.CreateConstGEP2_32(slot_ty_, s, 0, unsigned(1 + k)), true);
        }
        loaded_in_[a] = cur_seg_;
    }
    // Node i of the current segment (which ends before node end), into its slot when read after it.
    void seg_node(uint32_t i, uint32_t end, llvm::Value* p, llvm::Value* params) {
        const Node& nd = g_.nodes[i];
        for (int k = 0; k < op_arity(nd.op); k++) avail(arg(nd, k));
        node(i, p, params);
        pick_choice(i);
        if (last_use_[i] < end || is_constant(i)) return;
        llvm::Value* s = slot(i);
        if (val_[i]->getType() == bt() || !slot_ty_->isArrayTy()) {
            b_.CreateStore(val_[i], s, true);
            return;
        }
        b_.CreateStore(val_[i], b_.CreateConstGEP2_32(slot_ty_, s, 0, 0), true);
        for (int k = 0; k < 3; k++)
            if (grad_[i][k]) b_.CreateStore(grad_[i][k], b_.CreateConstGEP2_32(slot_ty_, s, 0, unsigned(1 + k)), true);
    }

    // At a choice node i: under the specialisation, its kept operand's value and gradient where it is
    // decided, else its own.
    void pick_choice(uint32_t i) {
        int j = pt_->choice_of[i];
        if (j < 0) return;
        const isf_choice& ch = pt_->choices[j];
        // (The loop form reads spec->choice again in the segment, volatile: the address of every choice
        // byte is loop-invariant, and LICM hoisted them all into the loop's preheader, where the backend
        // that does not optimise spilled each to the stack on every call, 338 of them on the colonnade:
        // most of a call's time under a leaf's specialisation.)
        llvm::Value* base = spec_arg_ ? b_.CreateLoad(b_.getPtrTy(), b_.CreateStructGEP(spec_type(b_), spec_arg_, 0), true) : choice_;
        llvm::Value* st = b_.CreateLoad(b_.getInt8Ty(), b_.CreateConstGEP1_32(b_.getInt8Ty(), base, j));
        llvm::Value* is_l = b_.CreateICmpEQ(st, b_.getInt8(ISF_CHOICE_LEFT));
        llvm::Value* is_r = b_.CreateICmpEQ(st, b_.getInt8(ISF_CHOICE_RIGHT));
        auto pick = [&](llvm::Value* l, llvm::Value* r, llvm::Value* full) {
            return b_.CreateSelect(is_l, l, b_.CreateSelect(is_r, r, full));
        };
        val_[i] = pick(val_[ch.left], val_[ch.right], val_[i]);
        for (int k = 0; k < 3; k++) {
            if (!grad_[i][k]) continue;
            llvm::Value* gl = grad_[ch.left][k] ? grad_[ch.left][k] : c(0.0);
            llvm::Value* gr = grad_[ch.right][k] ? grad_[ch.right][k] : c(0.0);
            grad_[i][k] = pick(gl, gr, grad_[i][k]);
        }
    }

    // The straight-line form, for graphs of up to kFastCodegenSpecNodes nodes: the plain kernel's code
    // with a test of spec->live before every run of prunable nodes.
    void load_spec(const PruneTable* pt, llvm::Value* spec) {
        pt_ = pt;
        if (!pt) return;
        llvm::Type* ptr = b_.getPtrTy();
        choice_ = b_.CreateLoad(ptr, b_.CreateConstGEP1_32(ptr, spec, 0), "choice");
        live_ = b_.CreateLoad(ptr, b_.CreateConstGEP1_32(ptr, spec, 1), "live");
        find_last_uses();
    }
    // last_use_: per node its last user, the output's past the end (both forms)
    void find_last_uses() {
        last_use_.assign(g_.size(), 0);
        for (uint32_t u = 0; u < g_.size(); u++)
            for (int k = 0; k < op_arity(g_.nodes[u].op); k++) last_use_[arg(g_.nodes[u], k)] = u;
        last_use_[g_.outputs[0]] = uint32_t(g_.size());
    }

    // Node i; in a specialised kernel a prunable node is computed only where spec->live says so (its
    // value is poison on the other path, where nothing live reads it), one test for a run of nodes
    // with the same guard (prune.hpp), and a decided choice is its kept operand: the same double, and
    // the same gradient, as the full select where it decides.
    static constexpr uint32_t kNoGuard = 0xFFFFFFFFu;
    uint32_t open_guard_ = kNoGuard;
    llvm::BasicBlock *guard_from_ = nullptr, *guard_done_ = nullptr;
    std::vector<uint32_t> guarded_; // the nodes of the open run

    void open_run(uint32_t g) {
        guard_from_ = b_.GetInsertBlock();
        llvm::BasicBlock* body = llvm::BasicBlock::Create(ctx_, "live", fn_);
        guard_done_ = llvm::BasicBlock::Create(ctx_, "next", fn_);
        llvm::Value* l = b_.CreateLoad(b_.getInt8Ty(), b_.CreateConstGEP1_32(b_.getInt8Ty(), live_, g / 8));
        l = b_.CreateAnd(l, b_.getInt8(uint8_t(1u << (g % 8))));
        b_.CreateCondBr(b_.CreateICmpNE(l, b_.getInt8(0)), body, guard_done_);
        b_.SetInsertPoint(body);
        open_guard_ = g;
        guarded_.clear();
    }
    void close_run() {
        if (open_guard_ == kNoGuard) return;
        llvm::BasicBlock* body_end = b_.GetInsertBlock();
        b_.CreateBr(guard_done_);
        b_.SetInsertPoint(guard_done_);
        auto merge = [&](llvm::Value* v) -> llvm::Value* {
            if (!v || llvm::isa<llvm::Constant>(v)) return v; // (a constant needs no path)
            llvm::PHINode* phi = b_.CreatePHI(v->getType(), 2);
            phi->addIncoming(v, body_end);
            phi->addIncoming(llvm::PoisonValue::get(v->getType()), guard_from_);
            return phi;
        };
        uint32_t end = guarded_.empty() ? 0 : guarded_.back();
        for (uint32_t i : guarded_) {
            if (last_use_[i] <= end && i != g_.outputs[0]) continue; // read only inside the run
            val_[i] = merge(val_[i]);
            for (int k = 0; k < 3; k++) grad_[i][k] = merge(grad_[i][k]);
        }
        open_guard_ = kNoGuard;
    }

    // (Computing short runs unguarded was measured: slower to compile, BENCHMARKS.md "Pruning".)

    void emit_node(uint32_t i, llvm::Value* p, llvm::Value* params) {
        if (!pt_) return node(i, p, params);
        uint32_t g = pt_->prunable[i] ? pt_->guard[i] : kNoGuard;
        if (g != open_guard_) {
            close_run();
            if (g != kNoGuard) open_run(g);
        }
        node(i, p, params);
        if (g != kNoGuard) guarded_.push_back(i);
        pick_choice(i);
    }

    llvm::Value* libm(const char* name, llvm::Value* x, llvm::Value* y = nullptr) {
        llvm::Type* dbl = b_.getDoubleTy();
        llvm::FunctionType* fty = y ? llvm::FunctionType::get(dbl, {dbl, dbl}, false) : llvm::FunctionType::get(dbl, {dbl}, false);
        llvm::FunctionCallee f = m_.getOrInsertFunction(name, fty);
        auto one = [&](const std::vector<llvm::Value*>& a) -> llvm::Value* {
            llvm::CallInst* call = b_.CreateCall(f, a);
            call->addFnAttr(llvm::Attribute::NoBuiltin);
            call->addFnAttr(llvm::Attribute::NoUnwind);
            return call;
        };
        return y ? per_lane(one, {x, y}) : per_lane(one, {x});
    }
    llvm::Value* intrinsic(llvm::Intrinsic::ID id, llvm::Value* x) { return b_.CreateUnaryIntrinsic(id, x); }
    llvm::Value* isnan(llvm::Value* x) { return b_.CreateFCmpUNO(x, x); }

    void node(uint32_t i, llvm::Value* p, llvm::Value* params) {
        const Node& nd = g_.nodes[i];
        llvm::Type* dbl = b_.getDoubleTy();
        int ar = op_arity(nd.op);
        llvm::Value* a = ar > 0 ? val_[nd.a] : nullptr;
        llvm::Value* bv = ar > 1 ? val_[nd.b] : nullptr;
        llvm::Value* cv = ar > 2 ? val_[nd.c] : nullptr;
        llvm::Value* v = nullptr;
        switch (nd.op) {
        case Op::Const: v = c(nd.value); break;
        case Op::BConst: v = llvm::ConstantInt::get(bt(), nd.value != 0); break;
        case Op::Param: v = splat(b_.CreateLoad(dbl, b_.CreateConstGEP1_32(dbl, params, nd.iarg))); break;
        case Op::VarX:
        case Op::VarY:
        case Op::VarZ: // (batched: p[k * lanes + lane], coordinate k of each lane's point)
            v = b_.CreateAlignedLoad(vt(), b_.CreateConstGEP1_32(dbl, p, unsigned(int(nd.op) - int(Op::VarX)) * W_), llvm::Align(8));
            break;
        case Op::LodDepth: { // (runtime/noise.c: one definition for every kernel and the interpreter)
            llvm::Type* ptr = b_.getPtrTy();
            llvm::FunctionCallee f = m_.getOrInsertFunction("isf_lod_depth", llvm::FunctionType::get(dbl, {ptr, ptr, dbl}, false));
            llvm::Value* q = p;
            if (W_ > 1) { // (a lane's point gathered into an array of its own)
                llvm::IRBuilder<> eb(&fn_->getEntryBlock(), fn_->getEntryBlock().begin());
                q = eb.CreateAlloca(llvm::ArrayType::get(dbl, 3));
            }
            unsigned lane = 0;
            auto one = [&](const std::vector<llvm::Value*>&) -> llvm::Value* {
                if (W_ > 1)
                    for (unsigned k = 0; k < 3; k++)
                        b_.CreateStore(b_.CreateLoad(dbl, b_.CreateConstGEP1_32(dbl, p, k * W_ + lane)), b_.CreateConstGEP1_32(dbl, q, k));
                auto* call = b_.CreateCall(f, {q, b_.CreateConstGEP1_32(dbl, params, nd.iarg), lod_stretch_ir(b_, nd, params)});
                call->addFnAttr(llvm::Attribute::NoUnwind);
                lane++;
                return call;
            };
            v = per_lane(one, {c(0.0)});
            break;
        }
        case Op::Neg: v = b_.CreateFNeg(a); break;
        case Op::Add: v = b_.CreateFAdd(a, bv); break;
        case Op::Sub: v = b_.CreateFSub(a, bv); break;
        case Op::Mul: v = b_.CreateFMul(a, bv); break;
        case Op::Div: v = b_.CreateFDiv(a, bv); break;
        case Op::Square: v = b_.CreateFMul(a, a); break;
        case Op::PowI: v = powi(a, nd.iarg); break;
        case Op::Pow: {
            // C pow, with a negative base and a non-integer exponent counted as base 0
            llvm::Value* nonint = b_.CreateFCmpUNE(intrinsic(llvm::Intrinsic::floor, bv), bv);
            llvm::Value* clamp = b_.CreateAnd(b_.CreateFCmpOLT(a, c(0.0)), nonint);
            v = libm("pow", b_.CreateSelect(clamp, c(0.0), a), bv);
            break;
        }
        case Op::Sqrt: v = b_.CreateSelect(b_.CreateFCmpOLT(a, c(0.0)), c(0.0), intrinsic(llvm::Intrinsic::sqrt, a)); break;
        case Op::Exp: v = libm("exp", a); break;
        case Op::Log:
            v = b_.CreateSelect(b_.CreateFCmpOLT(a, c(DBL_MIN)), c(std::log(DBL_MIN)), libm("log", a));
            break;
        case Op::Sin: v = libm("sin", a); break;
        case Op::Cos: v = libm("cos", a); break;
        case Op::Abs: v = intrinsic(llvm::Intrinsic::fabs, a); break;
        case Op::Min: v = b_.CreateSelect(min_cond(a, bv), bv, a); break;
        case Op::Max: v = b_.CreateSelect(max_cond(a, bv), bv, a); break;
        case Op::Floor: v = intrinsic(llvm::Intrinsic::floor, a); break;
        case Op::Fract: v = b_.CreateFSub(a, intrinsic(llvm::Intrinsic::floor, a)); break;
        case Op::Lt: v = b_.CreateFCmpOLT(a, bv); break;
        case Op::Le: v = b_.CreateFCmpOLE(a, bv); break;
        case Op::Gt: v = b_.CreateFCmpOGT(a, bv); break;
        case Op::Ge: v = b_.CreateFCmpOGE(a, bv); break;
        case Op::Eq: v = b_.CreateFCmpOEQ(a, bv); break;
        case Op::Ne: v = b_.CreateFCmpUNE(a, bv); break;
        case Op::And: v = b_.CreateAnd(a, bv); break;
        case Op::Or: v = b_.CreateOr(a, bv); break;
        case Op::Not: v = b_.CreateNot(a); break;
        case Op::Select: v = b_.CreateSelect(a, bv, cv); break;
        case Op::Perlin:
        case Op::Sparse:
        case Op::Worley:
        case Op::Fractal: v = noise(i, nd, a, bv, cv); break;
        case Op::FractalLod: v = noise(i, nd, a, bv, cv, val_[nd.d]); break;
        }
        val_[i] = v;
        uint8_t mask = deps_[i];
        for (int k = 0; k < 3; k++) {
            if (!((mask >> k) & 1)) continue;
            llvm::Value* da = ar > 0 ? grad_[nd.a][k] : nullptr;
            llvm::Value* db = ar > 1 ? grad_[nd.b][k] : nullptr;
            llvm::Value* dc = ar > 2 ? grad_[nd.c][k] : nullptr;
            node_index_ = i;
            grad_[i][k] = derivative(nd, a, bv, v, da, db, dc);
        }
    }

    // A call of the noise's point function (runtime/noise.c): p in a stack array, the gradient into
    // another when some component of this node's gradient is needed (ngrad_[i]).
    // (F: FractalLod's footprint)
    llvm::Value* noise(uint32_t i, const Node& nd, llvm::Value* x, llvm::Value* y, llvm::Value* z, llvm::Value* F = nullptr) {
        llvm::Type* dbl = b_.getDoubleTy();
        llvm::Type* arr = llvm::ArrayType::get(dbl, 3);
        llvm::IRBuilder<> eb(&fn_->getEntryBlock(), fn_->getEntryBlock().begin()); // (static allocas: the
        llvm::Value* p = eb.CreateAlloca(arr);                                     // specialised kernels loop)
        bool want = deps_[i] != 0;
        llvm::Value* g = want ? static_cast<llvm::Value*>(eb.CreateAlloca(arr))
                              : static_cast<llvm::Value*>(llvm::ConstantPointerNull::get(llvm::PointerType::get(ctx_, 0)));
        if (W_ == 1) return noise_call(i, nd, p, g, x, y, z, F);
        // batched: a call per lane, its gradient gathered into the lanes of ngrad_[i]
        std::array<llvm::Value*, 3> ng{};
        for (int k = 0; k < 3 && want; k++) ng[size_t(k)] = llvm::PoisonValue::get(vt());
        llvm::Value* r = llvm::PoisonValue::get(vt());
        for (unsigned l = 0; l < W_; l++) {
            auto lane = [&](llvm::Value* v) { return v ? b_.CreateExtractElement(v, uint64_t(l)) : nullptr; };
            r = b_.CreateInsertElement(r, noise_call(i, nd, p, g, lane(x), lane(y), lane(z), lane(F)), uint64_t(l));
            for (int k = 0; k < 3 && want; k++)
                ng[size_t(k)] = b_.CreateInsertElement(ng[size_t(k)], ngrad_[i][size_t(k)], uint64_t(l));
        }
        if (want) ngrad_[i] = ng;
        return r;
    }
    // The call of noise(): p and g its arrays, x, y, z (and F) doubles.
    llvm::Value* noise_call(uint32_t i, const Node& nd, llvm::Value* p, llvm::Value* g, llvm::Value* x, llvm::Value* y,
                            llvm::Value* z, llvm::Value* F) {
        llvm::Type* dbl = b_.getDoubleTy();
        llvm::Type* i32 = b_.getInt32Ty();
        llvm::Type* ptr = b_.getPtrTy();
        bool want = deps_[i] != 0;
        b_.CreateStore(x, b_.CreateConstGEP1_32(dbl, p, 0));
        b_.CreateStore(y, b_.CreateConstGEP1_32(dbl, p, 1));
        b_.CreateStore(z, b_.CreateConstGEP1_32(dbl, p, 2));
        llvm::Value* seed = b_.getInt32(nd.iarg);
        llvm::Value* r = nullptr;
        auto fn = [&](const char* name, std::vector<llvm::Type*> tys) {
            return m_.getOrInsertFunction(name, llvm::FunctionType::get(dbl, tys, false));
        };
        switch (nd.op) {
        case Op::Perlin: r = b_.CreateCall(fn("isf_perlin", {ptr, i32, ptr}), {p, seed, g}); break;
        case Op::Sparse: r = b_.CreateCall(fn("isf_sparse", {ptr, i32, ptr}), {p, seed, g}); break;
        case Op::Worley: r = b_.CreateCall(fn("isf_worley", {ptr, i32, i32, ptr}), {p, b_.getInt32(nd.kind), seed, g}); break;
        case Op::FractalLod:
            r = b_.CreateCall(fn("isf_fractal_lod", {ptr, dbl, i32, i32, dbl, dbl, i32, ptr}),
                              {p, F, b_.getInt32(nd.kind), b_.getInt32(nd.count), cd(nd.value), cd(nd.value2), seed, g});
            break;
        default:
            r = b_.CreateCall(fn("isf_fractal", {ptr, i32, i32, dbl, dbl, i32, ptr}),
                              {p, b_.getInt32(nd.kind), b_.getInt32(nd.count), cd(nd.value), cd(nd.value2), seed, g});
        }
        llvm::cast<llvm::CallInst>(r)->addFnAttr(llvm::Attribute::NoUnwind);
        if (want)
            for (int k = 0; k < 3; k++) ngrad_[i][k] = b_.CreateLoad(dbl, b_.CreateConstGEP1_32(dbl, g, k));
        return r;
    }

    // (b < a || isnan(a)): min picks b
    llvm::Value* min_cond(llvm::Value* a, llvm::Value* b) { return b_.CreateOr(b_.CreateFCmpOLT(b, a), isnan(a)); }
    llvm::Value* max_cond(llvm::Value* a, llvm::Value* b) { return b_.CreateOr(b_.CreateFCmpOGT(b, a), isnan(a)); }

    // binary powering, as point_ops.hpp's powi
    llvm::Value* powi(llvm::Value* x, int n) {
        unsigned e = n < 0 ? 0u - unsigned(n) : unsigned(n);
        llvm::Value* r = c(1.0);
        llvm::Value* base = x;
        while (e) {
            if (e & 1u) r = b_.CreateFMul(r, base);
            e >>= 1;
            if (e) base = b_.CreateFMul(base, base);
        }
        return n < 0 ? b_.CreateFDiv(c(1.0), r) : r;
    }

    // The derivative rules of interp.cpp; a null derivative is a structural zero.
    llvm::Value* derivative(const Node& nd, llvm::Value* a, llvm::Value* b, llvm::Value* v, llvm::Value* da,
                            llvm::Value* db, llvm::Value* dc) {
        auto zero_or = [&](llvm::Value* d) { return d ? d : c(0.0); };
        switch (nd.op) {
        case Op::VarX:
        case Op::VarY:
        case Op::VarZ: return c(1.0);
        case Op::Neg: return b_.CreateFNeg(da);
        case Op::Add: return da && db ? b_.CreateFAdd(da, db) : da ? da : db;
        case Op::Sub: return da && db ? b_.CreateFSub(da, db) : da ? da : b_.CreateFNeg(db);
        case Op::Mul:
            if (da && db) return b_.CreateFAdd(b_.CreateFMul(da, b), b_.CreateFMul(a, db));
            return da ? b_.CreateFMul(da, b) : b_.CreateFMul(a, db);
        case Op::Div:
            if (db) {
                llvm::Value* t = b_.CreateFMul(v, db);
                return da ? b_.CreateFDiv(b_.CreateFSub(da, t), b) : b_.CreateFDiv(b_.CreateFNeg(t), b);
            }
            return b_.CreateFDiv(da, b);
        case Op::Square: return b_.CreateFMul(b_.CreateFAdd(a, a), da);
        case Op::PowI: return b_.CreateFMul(b_.CreateFMul(c(double(nd.iarg)), powi(a, nd.iarg - 1)), da);
        case Op::Pow: {
            llvm::Value* nonint = b_.CreateFCmpUNE(intrinsic(llvm::Intrinsic::floor, b), b);
            llvm::Value* clamped = b_.CreateAnd(b_.CreateFCmpOLT(a, c(0.0)), nonint);
            llvm::Value* base = b_.CreateSelect(clamped, c(0.0), a);
            llvm::Value* ta = nullptr;
            llvm::Value* tb = nullptr;
            if (da) {
                llvm::Value* t = b_.CreateFMul(b_.CreateFMul(b, libm("pow", base, b_.CreateFSub(b, c(1.0)))), da);
                ta = b_.CreateSelect(clamped, c(0.0), t);
            }
            if (db) {
                llvm::Value* t = b_.CreateFMul(b_.CreateFMul(v, libm("log", base)), db);
                tb = b_.CreateSelect(b_.CreateFCmpOGT(base, c(0.0)), t, c(0.0));
            }
            return ta && tb ? b_.CreateFAdd(ta, tb) : ta ? ta : tb;
        }
        case Op::Sqrt:
            return b_.CreateSelect(b_.CreateFCmpOGT(a, c(0.0)), b_.CreateFMul(da, b_.CreateFDiv(c(0.5), v)), c(0.0));
        case Op::Exp: return b_.CreateFMul(da, v);
        case Op::Log: return b_.CreateSelect(b_.CreateFCmpOLT(a, c(DBL_MIN)), c(0.0), b_.CreateFDiv(da, a));
        case Op::Sin: return b_.CreateFMul(da, libm("cos", a));
        case Op::Cos: return b_.CreateFMul(da, b_.CreateFNeg(libm("sin", a)));
        case Op::Abs: return b_.CreateSelect(b_.CreateFCmpOLT(a, c(0.0)), b_.CreateFNeg(da), da);
        case Op::Min: return b_.CreateSelect(min_cond(a, b), zero_or(db), zero_or(da));
        case Op::Max: return b_.CreateSelect(max_cond(a, b), zero_or(db), zero_or(da));
        case Op::Fract: return da;
        case Op::Select: return b_.CreateSelect(a, zero_or(db), zero_or(dc));
        case Op::Perlin:
        case Op::Sparse:
        case Op::Worley:
        case Op::Fractal:
        case Op::FractalLod: {
            // the chain rule, over the arguments present, in the order a, b, c (as interp.cpp; not
            // through FractalLod's footprint)
            const std::array<llvm::Value*, 3>& ng = ngrad_[node_index_];
            llvm::Value* ds[3] = {da, db, dc};
            llvm::Value* r = nullptr;
            for (int j = 0; j < 3; j++) {
                if (!ds[j]) continue;
                llvm::Value* t = b_.CreateFMul(ng[j], ds[j]);
                r = r ? b_.CreateFAdd(r, t) : t;
            }
            return r ? r : c(0.0);
        }
        case Op::Const:
        case Op::BConst:
        case Op::Param:
        case Op::LodDepth:
        case Op::Floor:
        case Op::Lt:
        case Op::Le:
        case Op::Gt:
        case Op::Ge:
        case Op::Eq:
        case Op::Ne:
        case Op::And:
        case Op::Or:
        case Op::Not: return c(0.0);
        }
        return c(0.0);
    }
};

// isf_raa: c, u, v, t, k, lo, hi
constexpr int kRaaDoubles = 7;
static_assert(sizeof(isf_raa) == 8 * kRaaDoubles, "isf_raa is 7 doubles");

class RaaGen {
  public:
    RaaGen(llvm::Module& m, const Graph& g) : m_(m), ctx_(m.getContext()), b_(ctx_), g_(g) {}

    // The rAA kernel (isf_raa_fn), or with a table its specialised form (isf_raa_spec_fn).
    void build(const std::string& name, const PruneTable* pt = nullptr) {
        llvm::Type* ptr = b_.getPtrTy();
        llvm::Type* dbl = b_.getDoubleTy();
        raa_ty_ = llvm::ArrayType::get(dbl, kRaaDoubles);
        auto* fty = pt ? llvm::FunctionType::get(b_.getInt32Ty(), {ptr, ptr, ptr, ptr, ptr}, false)
                       : llvm::FunctionType::get(b_.getVoidTy(), {ptr, ptr, ptr}, false);
        llvm::Function* fn = llvm::Function::Create(fty, llvm::Function::ExternalLinkage, name, m_);
        fn->addFnAttr(llvm::Attribute::NoUnwind);
        for (auto& a : fn->args()) a.addAttr(llvm::Attribute::NoAlias);
        xyz_ = fn->getArg(0);
        params_ = fn->getArg(1);
        llvm::Value* out = fn->getArg(pt ? 4 : 2);
        b_.SetInsertPoint(llvm::BasicBlock::Create(ctx_, "entry", fn));
        size_t n = g_.size();
        // (the slots reused by liveness: the colonnade's 823 values would span 46 KiB of stack, more than
        // the L1 cache, where its largest live set needs a few KiB)
        std::vector<uint32_t> plan;
        std::vector<llvm::Value*> slots(slot_plan(g_, &plan));
        for (auto& v : slots) v = b_.CreateAlloca(raa_ty_, nullptr, "s");
        slot_.assign(n, nullptr);
        for (uint32_t i = 0; i < n; i++) slot_[i] = slots[plan[i]];
        if (!pt) {
            for (uint32_t i = 0; i < n; i++) emit(i, nullptr);
            b_.CreateMemCpy(out, llvm::MaybeAlign(8), slot_[g_.outputs[0]], llvm::MaybeAlign(8), 8 * kRaaDoubles);
            b_.CreateRetVoid();
            return;
        }
        build_spec(fn, *pt, out);
    }

  private:
    // The specialised kernel: a loop over the specialisation's segments (spec->segs), a jump to each
    // (a switch on its number) that computes the segment's nodes; the segments it does not list are
    // not looked at.  The same code for a node as the plain kernel's, so the same doubles.
    void build_spec(llvm::Function* fn, const PruneTable& pt, llvm::Value* out) {
        llvm::Type* i32 = b_.getInt32Ty();
        llvm::Value* spec = fn->getArg(2);
        choice_ = b_.CreateLoad(b_.getPtrTy(), b_.CreateStructGEP(spec_type(b_), spec, 0), "choice");
        decided_ = fn->getArg(3);
        count_ = b_.CreateAlloca(i32, nullptr, "count");
        b_.CreateStore(b_.getInt32(0), count_);
        llvm::StructType* st = spec_type(b_);
        segment_loop(b_, fn, pt, g_.size(), spec_field(b_, st, spec, kSpecSegs), spec_field(b_, st, spec, kSpecNsegs),
                     [&](uint32_t, uint32_t begin, uint32_t end) {
            for (uint32_t i = begin; i < end; i++) emit(i, &pt);
        });
        // the surface: the slot of spec->out
        llvm::Value* at = spec_field(b_, st, spec, kSpecOut);
        copy_standin(b_, fn, at, out, standins(g_, pt), slot_, g_.outputs[0], 8 * kRaaDoubles);
        b_.CreateRet(b_.CreateLoad(i32, count_));
    }

    // Node i into its slot; with a table, a choice node under the specialisation's choice.
    void emit(uint32_t i, const PruneTable* pt) {
        const Node& nd = g_.nodes[i];
        llvm::Value* z = slot_[i];
        int ar = op_arity(nd.op);
        auto [a, bb, cc] = operand_slots(nd, slot_);
        if (pt && pt->choice_of[i] >= 0) {
            // decided: the kept operand; undecided: the rule, which may decide it here (raa.c)
            llvm::Type* i8 = b_.getInt8Ty();
            llvm::Type* i32 = b_.getInt32Ty();
            int j = pt->choice_of[i];
            llvm::Value* st = b_.CreateConstGEP1_32(i8, choice_, j);
            llvm::Value* dec = b_.CreateConstGEP1_32(i8, decided_, j);
            const char* sym = nd.op == Op::Min ? "isf_raa_min_spec" : nd.op == Op::Max ? "isf_raa_max_spec" : "isf_raa_select_spec";
            llvm::Value* r = nd.op == Op::Select ? call_i32(sym, {z, a, bb, cc, st, dec}) : call_i32(sym, {z, a, bb, st, dec});
            b_.CreateStore(b_.CreateAdd(b_.CreateLoad(i32, count_), r), count_);
        } else {
            node(nd, z, a, bb, cc, xyz_, params_, ar > 3 ? slot_[nd.d] : nullptr);
        }
    }
    std::vector<llvm::Value*> slot_;
    llvm::Value *xyz_ = nullptr, *params_ = nullptr, *choice_ = nullptr, *decided_ = nullptr, *count_ = nullptr;

  public:
    void node(const Node& nd, llvm::Value* z, llvm::Value* a, llvm::Value* bb, llvm::Value* cc, llvm::Value* xyz,
              llvm::Value* params, llvm::Value* dd = nullptr) {
        llvm::Type* dbl = b_.getDoubleTy();
        int ar = op_arity(nd.op);
        switch (raa_form(g_, nd)) {
        case RaaForm::ScaleB: call("isf_raa_scale", {z, a, c(g_.nodes[nd.b].value)}); return;
        case RaaForm::ScaleA: call("isf_raa_scale", {z, bb, c(g_.nodes[nd.a].value)}); return;
        case RaaForm::DivC: call("isf_raa_divc", {z, a, c(g_.nodes[nd.b].value)}); return;
        case RaaForm::ScaleParamB: call("isf_raa_scale", {z, a, param_value(params, g_.nodes[nd.b].iarg)}); return;
        case RaaForm::ScaleParamA: call("isf_raa_scale", {z, bb, param_value(params, g_.nodes[nd.a].iarg)}); return;
        case RaaForm::Generic: break;
        }
        switch (nd.op) {
        case Op::Const: call("isf_raa_const", {z, c(nd.value)}); break;
        case Op::BConst: store_exact(z, c(nd.value)); break;
        case Op::Param: call("isf_raa_const", {z, param_value(params, nd.iarg)}); break;
        case Op::VarX:
        case Op::VarY:
        case Op::VarZ: {
            // the coordinate's affine part; its hull is made from it (the caller's is not read)
            llvm::Value* src = b_.CreateConstGEP1_32(raa_ty_, xyz, int(nd.op) - int(Op::VarX));
            call("isf_raa_var", {z, src});
            break;
        }
        case Op::LodDepth:
            call("isf_raa_lod_depth", {z, xyz, b_.CreateConstGEP1_32(dbl, params, nd.iarg), lod_stretch_ir(b_, nd, params)});
            break;
        case Op::PowI: call("isf_raa_powi", {z, a, b_.getInt32(nd.iarg)}); break;
        case Op::Perlin: call("isf_raa_perlin", {z, a, bb, cc, b_.getInt32(nd.iarg)}); break;
        case Op::Sparse: call("isf_raa_sparse", {z, a, bb, cc, b_.getInt32(nd.iarg)}); break;
        case Op::Worley: call("isf_raa_worley", {z, a, bb, cc, b_.getInt32(nd.kind), b_.getInt32(nd.iarg)}); break;
        case Op::Fractal:
            call("isf_raa_fractal", {z, a, bb, cc, b_.getInt32(nd.kind), b_.getInt32(nd.count), c(nd.value), c(nd.value2),
                                     b_.getInt32(nd.iarg)});
            break;
        case Op::FractalLod:
            call("isf_raa_fractal_lod", {z, a, bb, cc, dd, b_.getInt32(nd.kind), b_.getInt32(nd.count), c(nd.value),
                                         c(nd.value2), b_.getInt32(nd.iarg)});
            break;
        default: {
            const char* sym = op_raa_symbol(nd.op);
            if (ar == 1) call(sym, {z, a});
            else if (ar == 2) call(sym, {z, a, bb});
            else call(sym, {z, a, bb, cc});
        }
        }
    }

  private:
    llvm::Module& m_;
    llvm::LLVMContext& ctx_;
    llvm::IRBuilder<> b_;
    const Graph& g_;
    llvm::Type* raa_ty_ = nullptr;

    llvm::Value* c(double v) { return llvm::ConstantFP::get(b_.getDoubleTy(), v); }
    // parameter i's value (a double of the params array)
    llvm::Value* param_value(llvm::Value* params, int i) {
        return b_.CreateLoad(b_.getDoubleTy(), b_.CreateConstGEP1_32(b_.getDoubleTy(), params, i));
    }
    void store_exact(llvm::Value* z, llvm::Value* v) {
        llvm::Type* dbl = b_.getDoubleTy();
        b_.CreateStore(v, b_.CreateConstGEP1_32(dbl, z, 0));
        for (int k = 1; k < 5; k++) b_.CreateStore(c(0.0), b_.CreateConstGEP1_32(dbl, z, k));
        b_.CreateStore(v, b_.CreateConstGEP1_32(dbl, z, 5)); // the hull [v, v]
        b_.CreateStore(v, b_.CreateConstGEP1_32(dbl, z, 6));
    }
    llvm::CallInst* call(const char* sym, std::initializer_list<llvm::Value*> args, llvm::Type* ret = nullptr) {
        llvm::Function* f = m_.getFunction(sym);
        if (!f) {
            std::vector<llvm::Type*> tys;
            for (llvm::Value* a : args) tys.push_back(a->getType());
            f = llvm::Function::Create(llvm::FunctionType::get(ret ? ret : b_.getVoidTy(), tys, false),
                                       llvm::Function::ExternalLinkage, sym, m_);
        }
        return b_.CreateCall(f, args);
    }
    llvm::Value* call_i32(const char* sym, std::initializer_list<llvm::Value*> args) {
        return call(sym, args, b_.getInt32Ty());
    }
};


// The batched rAA kernel (isf_raa_batch_fn): each node is a call of its rule's batch form on ISF_LANES
// lanes (isf_raa_X_n, runtime/raa_lanes.c) in a stack slot of lanes; a slot is reused once the last
// node reading it is done (a node never gets the slot of its own operand: the batch forms require it).
class RaaBatchGen {
  public:
    RaaBatchGen(llvm::Module& m, const Graph& g, int spec_loop = -1)
        : m_(m), ctx_(m.getContext()), b_(ctx_), g_(g), spec_loop_(spec_loop) {}

    // The batched kernel (isf_raa_batch_fn), or with a table its specialised form
    // (isf_raa_batch_spec_fn: a specialisation per lane; the nodes live in any lane are computed).  The
    // specialised form of a graph of more than kFastCodegenSpecNodes nodes (or with spec_loop 1) loops
    // over the segments spec->segs lists, a jump each, and reads the surface at spec->out, as the
    // one-cell kernel does; a smaller graph's is straight-line code testing spec->live once a segment.
    void build(const std::string& name, const PruneTable* pt = nullptr) {
        llvm::Type* ptr = b_.getPtrTy();
        llvm::Type* i8 = b_.getInt8Ty();
        llvm::Type* i32 = b_.getInt32Ty();
        lanes_ty_ = llvm::ArrayType::get(b_.getDoubleTy(), kRaaDoubles * ISF_LANES);
        auto* fty = pt ? llvm::FunctionType::get(i32, {i32, ptr, ptr, ptr, ptr, ptr}, false)
                       : llvm::FunctionType::get(b_.getVoidTy(), {i32, ptr, ptr, ptr}, false);
        llvm::Function* fn = llvm::Function::Create(fty, llvm::Function::ExternalLinkage, name, m_);
        fn->addFnAttr(llvm::Attribute::NoUnwind);
        for (unsigned k = 1; k < fn->arg_size(); k++) fn->getArg(k)->addAttr(llvm::Attribute::NoAlias);
        n_ = fn->getArg(0);
        xyz_ = fn->getArg(1);
        params_ = fn->getArg(2);
        llvm::Value* out = fn->getArg(pt ? 5 : 3);
        b_.SetInsertPoint(llvm::BasicBlock::Create(ctx_, "entry", fn));
        llvm::Value* sl = pt ? fn->getArg(3) : nullptr;
        llvm::Value* live = nullptr;
        if (pt) {
            choice_ = sl; // isf_spec_lanes: ISF_LANES choice pointers first
            live = spec_field(b_, spec_lanes_type(b_), sl, kSpecLive);
            decided_ = fn->getArg(4);
            count_ = b_.CreateAlloca(i32, nullptr, "count");
            b_.CreateStore(b_.getInt32(0), count_);
            state_ = b_.CreateAlloca(llvm::ArrayType::get(i8, ISF_LANES), nullptr, "state"); // a choice's byte, every lane
        }
        size_t n = g_.size();
        std::vector<uint32_t> plan;
        size_t nslots = slot_plan(g_, &plan);
        std::vector<llvm::Value*> slots(nslots, nullptr);
        slot_.assign(n, nullptr);
        {
            llvm::IRBuilder<> eb(&fn->getEntryBlock(), fn->getEntryBlock().begin()); // (the function's slots)
            for (size_t k = 0; k < nslots; k++) slots[k] = eb.CreateAlloca(lanes_ty_, nullptr, "s");
        }
        for (uint32_t i = 0; i < n; i++) slot_[i] = slots[plan[i]];
        bool loop = pt && (spec_loop_ >= 0 ? spec_loop_ == 1 : n > kFastCodegenSpecNodes);
        const size_t bytes = 8 * kRaaDoubles * ISF_LANES;
        if (loop) {
            llvm::StructType* st = spec_lanes_type(b_);
            segment_loop(b_, fn, *pt, n, spec_field(b_, st, sl, kSpecSegs), spec_field(b_, st, sl, kSpecNsegs),
                         [&](uint32_t, uint32_t begin, uint32_t end) {
                for (uint32_t i = begin; i < end; i++) emit(i, pt);
            });
            // the surface: the slot of spec->out
            llvm::Value* at = spec_field(b_, st, sl, kSpecOut);
            copy_standin(b_, fn, at, out, standins(g_, *pt), slot_, g_.outputs[0], bytes);
            b_.CreateRet(b_.CreateLoad(i32, count_));
            return;
        }
        constexpr uint32_t kNoGuard = 0xFFFFFFFFu;
        uint32_t open = kNoGuard;
        llvm::BasicBlock* done = nullptr;
        for (uint32_t i = 0; i < n; i++) {
            // (a guarded node's slot holds what it held where the node is dead: only dead nodes read it)
            uint32_t gd = pt && pt->prunable[i] ? pt->guard[i] : kNoGuard;
            if (gd != open) { // one test of spec->live for a run of nodes with the same guard
                if (done) {
                    b_.CreateBr(done);
                    b_.SetInsertPoint(done);
                    done = nullptr;
                }
                open = gd;
                if (gd != kNoGuard) {
                    llvm::BasicBlock* body = llvm::BasicBlock::Create(ctx_, "live", fn);
                    done = llvm::BasicBlock::Create(ctx_, "next", fn);
                    llvm::Value* l = b_.CreateLoad(i8, b_.CreateConstGEP1_32(i8, live, gd / 8));
                    l = b_.CreateAnd(l, b_.getInt8(uint8_t(1u << (gd % 8))));
                    b_.CreateCondBr(b_.CreateICmpNE(l, b_.getInt8(0)), body, done);
                    b_.SetInsertPoint(body);
                }
            }
            emit(i, pt);
        }
        if (done) {
            b_.CreateBr(done);
            b_.SetInsertPoint(done);
        }
        b_.CreateMemCpy(out, llvm::MaybeAlign(8), slot_[g_.outputs[0]], llvm::MaybeAlign(8), bytes);
        if (pt) b_.CreateRet(b_.CreateLoad(i32, count_));
        else b_.CreateRetVoid();
    }

  private:
    // Node i into its slot; with a table, a choice node under every lane's choice (its decisions go to
    // decided[j * ISF_LANES + lane]).
    void emit(uint32_t i, const PruneTable* pt) {
        const Node& nd = g_.nodes[i];
        int ar = op_arity(nd.op);
        auto [a, bb, cc] = operand_slots(nd, slot_);
        if (pt && pt->choice_of[i] >= 0) {
            llvm::Type* ptr = b_.getPtrTy();
            llvm::Type* i8 = b_.getInt8Ty();
            int j = pt->choice_of[i];
            for (int l = 0; l < ISF_LANES; l++) {
                llvm::Value* cl = b_.CreateLoad(ptr, b_.CreateConstGEP1_32(ptr, choice_, l));
                b_.CreateStore(b_.CreateLoad(i8, b_.CreateConstGEP1_32(i8, cl, j)), b_.CreateConstGEP1_32(i8, state_, l));
            }
            llvm::Value* dec = b_.CreateConstGEP1_32(i8, decided_, j * ISF_LANES);
            const char* sym = nd.op == Op::Min ? "isf_raa_min_spec_n" : nd.op == Op::Max ? "isf_raa_max_spec_n" : "isf_raa_select_spec_n";
            llvm::Value* r = nd.op == Op::Select ? call_i32(sym, {n_, slot_[i], a, bb, cc, state_, dec})
                                                 : call_i32(sym, {n_, slot_[i], a, bb, state_, dec});
            b_.CreateStore(b_.CreateAdd(b_.CreateLoad(b_.getInt32Ty(), count_), r), count_);
        } else {
            node(nd, slot_[i], a, bb, cc, xyz_, params_, ar > 3 ? slot_[nd.d] : nullptr);
        }
    }
    std::vector<llvm::Value*> slot_;
    llvm::Value *xyz_ = nullptr, *params_ = nullptr, *choice_ = nullptr, *decided_ = nullptr, *count_ = nullptr,
                *state_ = nullptr;

  private:
    llvm::Module& m_;
    llvm::LLVMContext& ctx_;
    llvm::IRBuilder<> b_;
    const Graph& g_;
    int spec_loop_ = -1;
    llvm::Type* lanes_ty_ = nullptr;
    llvm::Value* n_ = nullptr;
    llvm::Value* c(double v) { return llvm::ConstantFP::get(b_.getDoubleTy(), v); }
    // parameter i's value (a double of the params array)
    llvm::Value* param_value(llvm::Value* params, int i) {
        return b_.CreateLoad(b_.getDoubleTy(), b_.CreateConstGEP1_32(b_.getDoubleTy(), params, i));
    }

    void node(const Node& nd, llvm::Value* z, llvm::Value* a, llvm::Value* bb, llvm::Value* cc, llvm::Value* xyz,
              llvm::Value* params, llvm::Value* dd) {
        llvm::Type* dbl = b_.getDoubleTy();
        switch (raa_form(g_, nd)) {
        case RaaForm::ScaleB: call("isf_raa_scale_n", {n_, z, a, c(g_.nodes[nd.b].value)}); return;
        case RaaForm::ScaleA: call("isf_raa_scale_n", {n_, z, bb, c(g_.nodes[nd.a].value)}); return;
        case RaaForm::DivC: call("isf_raa_divc_n", {n_, z, a, c(g_.nodes[nd.b].value)}); return;
        case RaaForm::ScaleParamB: call("isf_raa_scale_n", {n_, z, a, param_value(params, g_.nodes[nd.b].iarg)}); return;
        case RaaForm::ScaleParamA: call("isf_raa_scale_n", {n_, z, bb, param_value(params, g_.nodes[nd.a].iarg)}); return;
        case RaaForm::Generic: break;
        }
        switch (nd.op) {
        case Op::Const: call("isf_raa_const_n", {n_, z, c(nd.value)}); break;
        case Op::BConst: call("isf_raa_exact_n", {n_, z, c(nd.value)}); break;
        case Op::Param: call("isf_raa_const_n", {n_, z, param_value(params, nd.iarg)}); break;
        case Op::VarX:
        case Op::VarY:
        case Op::VarZ:
            call("isf_raa_var_n", {n_, z, b_.CreateConstGEP1_32(lanes_ty_, xyz, int(nd.op) - int(Op::VarX))});
            break;
        case Op::LodDepth:
            call("isf_raa_lod_depth_n",
                 {n_, z, xyz, b_.CreateConstGEP1_32(dbl, params, nd.iarg), lod_stretch_ir(b_, nd, params)});
            break;
        case Op::PowI: call("isf_raa_powi_n", {n_, z, a, b_.getInt32(nd.iarg)}); break;
        case Op::Perlin: call("isf_raa_perlin_n", {n_, z, a, bb, cc, b_.getInt32(nd.iarg)}); break;
        case Op::Sparse: call("isf_raa_sparse_n", {n_, z, a, bb, cc, b_.getInt32(nd.iarg)}); break;
        case Op::Worley: call("isf_raa_worley_n", {n_, z, a, bb, cc, b_.getInt32(nd.kind), b_.getInt32(nd.iarg)}); break;
        case Op::Fractal:
            call("isf_raa_fractal_n", {n_, z, a, bb, cc, b_.getInt32(nd.kind), b_.getInt32(nd.count), c(nd.value),
                                       c(nd.value2), b_.getInt32(nd.iarg)});
            break;
        case Op::FractalLod:
            call("isf_raa_fractal_lod_n", {n_, z, a, bb, cc, dd, b_.getInt32(nd.kind), b_.getInt32(nd.count),
                                           c(nd.value), c(nd.value2), b_.getInt32(nd.iarg)});
            break;
        default: {
            std::string sym = std::string(op_raa_symbol(nd.op)) + "_n";
            int ar = op_arity(nd.op);
            if (ar == 1) call(sym, {n_, z, a});
            else if (ar == 2) call(sym, {n_, z, a, bb});
            else call(sym, {n_, z, a, bb, cc});
        }
        }
    }
    llvm::Value* call(const std::string& sym, std::initializer_list<llvm::Value*> args, llvm::Type* ret = nullptr) {
        llvm::Function* f = m_.getFunction(sym);
        if (!f) {
            std::vector<llvm::Type*> tys;
            for (llvm::Value* v : args) tys.push_back(v->getType());
            f = llvm::Function::Create(llvm::FunctionType::get(ret ? ret : b_.getVoidTy(), tys, false),
                                       llvm::Function::ExternalLinkage, sym, m_);
        }
        return b_.CreateCall(f, args);
    }
    llvm::Value* call_i32(const std::string& sym, std::initializer_list<llvm::Value*> args) {
        return call(sym, args, b_.getInt32Ty());
    }
};
} // namespace

size_t raa_batch_slots(const Graph& g) { return slot_plan(g, nullptr); }

std::unique_ptr<llvm::Module> build_kernels(llvm::LLVMContext& ctx, const Graph& g, const KernelNames& names,
                                            std::string& err, const PruneTable* prune, int spec_loop) {
    auto m = std::make_unique<llvm::Module>("isf_kernels", ctx);
    if (!names.point.empty()) PointGen(*m, g).build(names.point);
    if (!names.value.empty()) PointGen(*m, g).build_value(names.value);
    if (!names.raa.empty()) RaaGen(*m, g).build(names.raa);
    if (!names.raa_batch.empty()) RaaBatchGen(*m, g).build(names.raa_batch);
    if (!names.point_batch.empty()) PointGen(*m, g, -1, ISF_POINT_LANES).build(names.point_batch);
    if (!names.value_batch.empty()) PointGen(*m, g, -1, ISF_POINT_LANES).build_value(names.value_batch);
    if (prune && !prune->empty()) {
        if (!names.point_spec.empty()) PointGen(*m, g, spec_loop).build(names.point_spec, prune);
        if (!names.value_spec.empty()) PointGen(*m, g, spec_loop).build_value(names.value_spec, prune);
        if (!names.point_batch_spec.empty())
            PointGen(*m, g, spec_loop, ISF_POINT_LANES).build(names.point_batch_spec, prune);
        if (!names.value_batch_spec.empty())
            PointGen(*m, g, spec_loop, ISF_POINT_LANES).build_value(names.value_batch_spec, prune);
        if (!names.raa_spec.empty()) RaaGen(*m, g).build(names.raa_spec, prune);
        if (!names.raa_batch_spec.empty()) RaaBatchGen(*m, g, spec_loop).build(names.raa_batch_spec, prune);
    }
    // libm calls stay calls, with the semantics the interpreter sees
    for (llvm::Function& f : *m)
        for (llvm::BasicBlock& bb : f)
            for (llvm::Instruction& inst : bb)
                if (auto* call = llvm::dyn_cast<llvm::CallInst>(&inst))
                    if (llvm::Function* callee = call->getCalledFunction())
                        for (const char* name : kLibm)
                            if (callee->getName() == name) call->addFnAttr(llvm::Attribute::NoBuiltin);
    std::string verr;
    llvm::raw_string_ostream os(verr);
    if (llvm::verifyModule(*m, &os)) {
        err = "internal error: invalid kernel IR: " + os.str();
        return nullptr;
    }
    return m;
}

void optimize_module(llvm::Module& m, llvm::TargetMachine& tm, int level) {
    for (llvm::Function& f : m) {
        if (f.isDeclaration()) continue;
        f.addFnAttr("target-cpu", tm.getTargetCPU());
        f.addFnAttr("target-features", tm.getTargetFeatureString());
    }
    llvm::LoopAnalysisManager lam;
    llvm::FunctionAnalysisManager fam;
    llvm::CGSCCAnalysisManager cgam;
    llvm::ModuleAnalysisManager mam;
    llvm::PassBuilder pb(&tm);
    pb.registerModuleAnalyses(mam);
    pb.registerCGSCCAnalyses(cgam);
    pb.registerFunctionAnalyses(fam);
    pb.registerLoopAnalyses(lam);
    pb.crossRegisterProxies(lam, fam, cgam, mam);
    llvm::OptimizationLevel ol = level <= 0   ? llvm::OptimizationLevel::O0
                                 : level == 1 ? llvm::OptimizationLevel::O1
                                 : level == 2 ? llvm::OptimizationLevel::O2
                                              : llvm::OptimizationLevel::O3;
    if (level == kOptCombineOnly) {
        llvm::FunctionPassManager fpm;
        fpm.addPass(llvm::InstCombinePass());
        llvm::ModulePassManager mpm;
        mpm.addPass(llvm::createModuleToFunctionPassAdaptor(std::move(fpm)));
        mpm.run(m, mam);
        return;
    }
    llvm::ModulePassManager mpm = level <= 0 ? pb.buildO0DefaultPipeline(ol) : pb.buildPerModuleDefaultPipeline(ol);
    mpm.run(m, mam);
}

} // namespace isf

namespace isf {

bool emit_object(llvm::Module& m, llvm::TargetMachine& tm, llvm::SmallVectorImpl<char>& out, std::string& err) {
    llvm::raw_svector_ostream os(out);
    llvm::legacy::PassManager pm;
    if (tm.addPassesToEmitFile(pm, os, nullptr, llvm::CodeGenFileType::ObjectFile)) {
        err = "the target cannot emit object files";
        return false;
    }
    pm.run(m);
    return true;
}

} // namespace isf
