// The ORC LLJIT that turns a graph into its two kernels.  No LLVM type appears in this header.
#pragma once
#include "graph.hpp"

#include "isf/kernel.h"

#include <cstdint>
#include <memory>
#include <string>

namespace isf {

// The kernels are built and compiled side by side on JitOptions::threads threads, in modules packed per
// thread: the phases' times are summed over the modules (the time spent on all threads), wall_ms is
// the compile's.
struct JitTimings {
    double build_ms = 0;    // IR construction
    double optimize_ms = 0; // the new pass manager
    double codegen_ms = 0;  // machine code and linking in the JIT
    double wall_ms = 0;     // the whole of Jit::compile
    int threads = 1;        // the threads it ran on
};

struct PruneTable;

struct Kernels {
    isf_point_fn point = nullptr;
    isf_raa_fn raa = nullptr; // (null where JitOptions::plain_raa is off and the graph has choices)
    isf_value_fn value = nullptr; // the point kernel's value alone
    isf_raa_batch_fn raa_batch = nullptr; // the rAA kernel over a batch of cells
    isf_point_batch_fn point_batch = nullptr; // the point and value kernels at ISF_POINT_LANES points
    isf_value_batch_fn value_batch = nullptr;
    uint64_t handle = 0;          // for Jit::release
    // The specialised kernels and the graph's choices (isf/kernel.h, prune.hpp); null when the graph
    // has no choice (min, max, select) or JitOptions::prune is off.
    isf_point_spec_fn point_spec = nullptr;
    isf_raa_spec_fn raa_spec = nullptr;
    isf_value_spec_fn value_spec = nullptr;
    isf_raa_batch_spec_fn raa_batch_spec = nullptr; // the batched rAA kernel under a specialisation
    isf_point_batch_spec_fn point_batch_spec = nullptr; // the batched point and value kernels under one
    isf_value_batch_spec_fn value_batch_spec = nullptr;
    std::shared_ptr<const PruneTable> prune;
    isf_prune_info prune_info{}; // a view of *prune (copies share the table, so it stays valid)
    const isf_prune_info* prune_view() const { return prune ? &prune_info : nullptr; }
    // The graph's params (its own), and whether the kernels read the level of detail's 4 after them
    // (Graph::lod_params): a params array for the kernels holds Graph::kernel_params() values.
    int nparams = 0;
    bool lod = false;
};

// The batched rAA kernels keep a slot of ISF_LANES values (896 bytes) on the stack for every value
// alive at once (slots are reused as values die): a graph that needs more slots than this is compiled
// without them, and the renderer tests a cell a call (a hostile surface must not overflow a thread's
// stack).  The JIT and the ahead-of-time compiler both follow it.
constexpr size_t kMaxBatchSlots = 512;
size_t raa_batch_slots(const Graph& g);

struct JitOptions {
    int opt_level = 2; // 0..3 for the IR optimiser
    bool prune = true; // also the specialised kernels, where the graph has choices
    int spec_loop = -1; // the specialised point and value kernels' form (build_kernels): for tests
    int threads = 0;    // the threads that compile the kernels' modules side by side (0: every core);
                        // the code is the same for any count
    // Also the batched point and value kernels (isf_point_batch_fn and the others; their specialised
    // forms with prune).  Off: they are 3-7 times faster a point, but the renderer's points are a small
    // part of its time (band leaves take them: 1-2 % of a render) while they add 60-80 % to the compile
    // of a large graph (the colonnade; BENCHMARKS.md, "Batched point and value kernels").  The
    // ahead-of-time compiler (aot.cpp), whose compile is paid once, makes them always.
    bool point_batches = false;
    // The plain rAA kernels (Kernels::raa, raa_batch) where the graph has specialised ones too.  Off:
    // they are not made (null), and a renderer computes the plain ranges with the specialised kernels
    // under the root specialisation, whose doubles are the plain kernels' (isf_kernels.raa): a pruned
    // render never needs them, and they are a quarter of a large graph's compile (the colonnade, a
    // union of 216 spheres; BENCHMARKS.md, "Compiling what a render needs").  isfc render, preview, the
    // REPL and the C API turn it off (isfc render --no-prune keeps them, for an honest comparison).
    bool plain_raa = true;
    // The plain point kernel of a graph with choices past kFastCodegenPointNodes nodes compiled by the
    // backend that does not optimise (codegen.hpp): a pruned render shades with it only under
    // specialisations of many segments, and its optimised compile is the largest part of the JIT's time
    // (the colonnade's compile 0.62 -> 0.46 s on one thread, union_216's 0.72 -> 0.47 s), but those
    // shadings then cost more (the colonnade's render 4-5 % slower at 800 x 600).  The preview and the
    // REPL, which compile after every edit, turn it on; isfc render and the C API do not.
    bool fast_point = false;
};

class Jit {
  public:
    // The code's instruction set: the host CPU's (the default, the fastest), or the architecture's
    // baseline (x86-64 without extensions), the code `isfc compile --cpu generic` emits: the same
    // values on every CPU of the architecture (tests compare the two).
    enum class Cpu { Host, Generic };

    // One per process (and CPU) is enough; thread-safe.  Returns nullptr with err set when the host has
    // no usable target.
    static std::unique_ptr<Jit> create(std::string& err, Cpu cpu = Cpu::Host);
    ~Jit();

    // Compiles both kernels of g (outputs[0]).  Returns false with err on an internal error.
    bool compile(const Graph& g, Kernels& out, std::string& err, JitTimings* timings = nullptr,
                 const JitOptions& opt = {});
    // Frees the code of a compiled pair.
    void release(uint64_t handle);
    // The optimised LLVM IR of both kernels, as text (isfc emit-llvm).
    bool emit_llvm(const Graph& g, std::string& ir, std::string& err, const JitOptions& opt = {});
    // The CPU the code is generated for (LLVM's name: "x86-64" for Cpu::Generic on x86-64).
    std::string cpu() const;

  private:
    Jit();
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace isf
