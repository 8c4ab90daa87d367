# The C11 runtime: rAA arithmetic (shared with the JIT kernels), and (issue 3) the renderer.
# No FP contraction: the rules' error bounds assume every operation rounds once.
set(ISF_KERNEL_C_FLAGS -ffp-contract=off -fno-math-errno)

add_library(isf_runtime STATIC raa.c noise.c camera.c spec.c render.c workers.c queue.c records.c cells.c shade.c march.c progressive.c raycast.c reference.c threads.c metrics.c api.c image.c)
target_include_directories(isf_runtime PUBLIC include PRIVATE internal)
target_compile_options(isf_runtime PRIVATE ${ISF_WARNINGS} ${ISF_KERNEL_C_FLAGS})
target_link_libraries(isf_runtime PUBLIC m Threads::Threads)

# The batch forms' loops (raa_lanes.c) must be vectorised to pay.  Measured (bench/raa_lanes, BENCHMARKS.md
# "Batched rules"): gcc 12 vectorises the simplest lane forms only (add, sub, neg), clang 19 every one, 4
# lanes wide with AVX2.  So where the C compiler is gcc and clang-19 is installed (scripts/setup.sh
# installs it), that one file is compiled by clang; otherwise by the C compiler.  -fno-trapping-math lets a
# conditional floating-point operation run on every lane (the rules never read the exception flags: the
# values are the same); -O3 and the dynamic cost model let gcc vectorise loops with an epilogue.
set(ISF_LANES_FLAGS -O3 -fno-trapping-math -ffp-contract=off -fno-math-errno -fPIC -std=gnu11)
find_program(ISF_LANES_CLANG NAMES clang-19)
if(ISF_LANES_CLANG AND NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
  set(_lanes_obj ${CMAKE_CURRENT_BINARY_DIR}/raa_lanes_clang.o)
  # (the headers it includes, found by clang's depfile: noise_rules.h among them)
  add_custom_command(OUTPUT ${_lanes_obj}
    COMMAND ${ISF_LANES_CLANG} ${ISF_LANES_FLAGS} -I${CMAKE_CURRENT_SOURCE_DIR}/include
            -I${CMAKE_CURRENT_SOURCE_DIR}/internal -MD -MF ${_lanes_obj}.d -c ${CMAKE_CURRENT_SOURCE_DIR}/raa_lanes.c
            -o ${_lanes_obj}
    DEPENDS raa_lanes.c internal/raa_rules.h internal/noise_rules.h include/isf/raa.h include/isf/noise.h
    DEPFILE ${_lanes_obj}.d
    COMMENT "Compiling raa_lanes.c with clang-19 (vectorised batch rules)" VERBATIM)
  set_source_files_properties(${_lanes_obj} PROPERTIES EXTERNAL_OBJECT TRUE GENERATED TRUE)
  target_sources(isf_runtime PRIVATE ${_lanes_obj})
  # ($<TARGET_OBJECTS:isf_runtime> leaves it out: the shared libraries of package/ add it themselves)
  set(ISF_LANES_OBJECT ${_lanes_obj} CACHE INTERNAL "raa_lanes.c compiled by clang")
else()
  set(ISF_LANES_OBJECT "" CACHE INTERNAL "raa_lanes.c compiled by clang")
  target_sources(isf_runtime PRIVATE raa_lanes.c)
  if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
    set_source_files_properties(raa_lanes.c PROPERTIES COMPILE_OPTIONS "-O3;-fvect-cost-model=dynamic;-fno-trapping-math")
  else() # (clang: the sanitizer and fuzzing builds)
    set_source_files_properties(raa_lanes.c PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
  endif()
endif()
