// LLVM code generation of the two kernels of a graph (see runtime/include/isf/kernel.h for their ABI).
// One of the files (with jit.cpp and aot.cpp) that include LLVM headers.
#pragma once
#include "graph.hpp"
#include "jit.hpp" // (kMaxBatchSlots, raa_batch_slots)

#include "isf/kernel.h"

#include <llvm/IR/LLVMContext.h>
#include <llvm/IR/Module.h>
#include <llvm/Target/TargetMachine.h>

#include <memory>
#include <string>

namespace isf {

struct KernelNames {
    std::string point = "isf_kernel_point";
    std::string raa = "isf_kernel_raa";
    std::string value = "isf_kernel_value";
    // The specialised kernels (isf/kernel.h), made when these are set and the graph has choices.
    std::string point_spec, raa_spec, value_spec;
    // The batched rAA kernel (isf_raa_batch_fn), made when set; its specialised form
    // (isf_raa_batch_spec_fn) when set and the graph has choices.
    std::string raa_batch, raa_batch_spec;
    // The batched point and value kernels (isf_point_batch_fn, isf_value_batch_fn), made when set, and
    // their specialised forms when set and the graph has choices.
    std::string point_batch, value_batch, point_batch_spec, value_batch_spec;
};
struct PruneTable;

// Builds a module holding the kernels (point, value, rAA) whose names are not empty, and the specialised
// ones when prune has choices and their names are set; the rAA kernels call the rules isf_raa_* of
// runtime/raa.c.
// Returns nullptr with err set on failure (an internal error).
// spec_loop: the form of the specialised point and value kernels (codegen.cpp, PointGen::body): 0
// straight-line code testing every segment, 1 the loop over the specialisation's segments, -1 (the
// default) the loop past kFastCodegenSpecNodes nodes, else the straight line.  Both compute the same
// doubles.
std::unique_ptr<llvm::Module> build_kernels(llvm::LLVMContext& ctx, const Graph& g, const KernelNames& names,
                                            std::string& err, const PruneTable* prune = nullptr, int spec_loop = -1);

// Optimises the module for tm (the new pass manager, O2 by default; 0: the O0 pipeline; or
// kOptCombineOnly: instcombine alone).
void optimize_module(llvm::Module& m, llvm::TargetMachine& tm, int level = 2);
// The loop form of the specialised point and value kernels (graphs of more than kFastCodegenSpecNodes
// nodes, compiled by the backend that does not optimise) gets instcombine alone: on the colonnade it
// compiles in 0.9 s of CPU against 1.25 s with the O1 pipeline, and its kernels are faster too (under a
// leaf's specialisation: point 400 against 440 ns, value 265 against 295 ns; jit_bench), since O1's loop
// passes hoist the segments' invariants into the loop's preheader, where the backend spills them.
constexpr int kOptCombineOnly = -1;

// The backend's time grows faster than linearly with the size of a kernel's one basic block (measured:
// 6800 nodes, 1.9 s at the default level against 0.15 s without optimisation), while on small kernels
// the optimised code is some 20% faster: kernels of graphs bigger than this are compiled by a target
// machine that does not optimise (the IR optimiser still runs on every kernel).  The JIT and the
// ahead-of-time compiler (aot.cpp) both follow it, so that both make the same code.
constexpr size_t kFastCodegenNodes = 2000;
// The specialised kernels have a branch for every run of prunable nodes: their backend time grows
// sooner (the colonnade's 823 nodes: 1.5 s of 2.4 s at O2 with the optimising backend).  The JIT
// compiles them in modules of their own: the rAA kernels' time is in their rules, not their own code
// (calls on stack slots), so they are not optimised at all (O0, the backend too: on the colonnade O1
// took 1.3 s of the 2.2 s compile and its renders were no faster); the point and value kernels are
// compiled at O1 without backend optimisation past this size, as the loop over the segments
// (isf/kernel.h, ISF_SPEC_LOOP_NODES: the runtime knows the form from it).
constexpr size_t kFastCodegenSpecNodes = ISF_SPEC_LOOP_NODES;
// With JitOptions::fast_point (the preview and the REPL), the plain point kernel (value and gradient:
// four values a node, the largest of the kernels) of a graph with choices past this size is compiled
// by the backend that does not optimise: a pruned render shades with it only under specialisations of
// many segments, a few per cent of its evaluations, while its optimised compile was the largest part
// of the JIT's time (callgrind at 400 x 300, 1 thread: union_216's compile 6.06 -> 2.87 G
// instructions, its render 6.14 -> 6.24 G; the colonnade's 3.71 -> 3.20 G and 2.79 -> 2.89 G;
// BENCHMARKS.md).  Either backend gives the same doubles (the same IR, no contraction).
constexpr size_t kFastCodegenPointNodes = ISF_SPEC_LOOP_NODES;

// Machine code for the module, as an object file in memory.  Returns false with err on failure.
bool emit_object(llvm::Module& m, llvm::TargetMachine& tm, llvm::SmallVectorImpl<char>& out, std::string& err);

} // namespace isf
