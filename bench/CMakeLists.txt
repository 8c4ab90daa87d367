# Benchmarks (never pass/fail tests): figures go to BENCHMARKS.md.
add_executable(jit_bench jit_bench.cpp)
target_link_libraries(jit_bench PRIVATE isf_compiler)
add_executable(tightness tightness.cpp)
target_link_libraries(tightness PRIVATE isf_compiler)
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE isf_compiler)
add_executable(noise_tightness noise_tightness.cpp)
target_link_libraries(noise_tightness PRIVATE isf_compiler)
