# Benchmarks (never pass/fail tests): figures go to BENCHMARKS.md.
add_executable(jit_bench jit_bench.cpp)
target_link_libraries(jit_bench PRIVATE isf_compiler)
add_executable(tightness tightness.cpp)
target_link_libraries(tightness PRIVATE isf_compiler)
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE isf_compiler)
add_executable(noise_tightness noise_tightness.cpp)
target_link_libraries(noise_tightness PRIVATE isf_compiler)
# Line charts (error against time, ...) into RGB float images, for the benchmarks and their PNGs.
add_library(isf_plot STATIC plot.cpp)
target_include_directories(isf_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(isf_plot PRIVATE ${ISF_WARNINGS})
# bench/run: run time against error (and --scaling); see BENCHMARKS.md.
add_executable(error_bench error_bench.cpp)
target_link_libraries(error_bench PRIVATE isf_compiler isf_image isf_plot)
target_compile_options(error_bench PRIVATE ${ISF_WARNINGS})
target_compile_definitions(error_bench PRIVATE ISF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
