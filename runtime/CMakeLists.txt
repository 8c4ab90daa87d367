# The C11 runtime: rAA arithmetic (shared with the JIT kernels), and (issue 3) the renderer.
# No FP contraction: the rules' error bounds assume every operation rounds once.
set(ISF_KERNEL_C_FLAGS -ffp-contract=off -fno-math-errno)

add_library(isf_runtime STATIC raa.c noise.c camera.c spec.c render.c workers.c queue.c records.c cells.c shade.c march.c progressive.c raycast.c reference.c threads.c metrics.c api.c image.c)
target_include_directories(isf_runtime PUBLIC include PRIVATE internal)
target_compile_options(isf_runtime PRIVATE ${ISF_WARNINGS} ${ISF_KERNEL_C_FLAGS})
target_link_libraries(isf_runtime PUBLIC m Threads::Threads)

