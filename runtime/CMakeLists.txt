# The C11 runtime: rAA arithmetic (shared with the JIT kernels), and (issue 3) the renderer.
set(ISF_KERNEL_C_FLAGS -ffp-contract=off -fno-math-errno)

add_library(isf_runtime STATIC raa.c)
target_include_directories(isf_runtime PUBLIC include)
target_compile_options(isf_runtime PRIVATE ${ISF_WARNINGS} ${ISF_KERNEL_C_FLAGS})
target_link_libraries(isf_runtime PUBLIC m)

# The same rules as LLVM bitcode: the compiler links it into every rAA kernel and inlines it.
set(ISF_RAA_BC ${CMAKE_CURRENT_BINARY_DIR}/raa.bc CACHE INTERNAL "")
add_custom_command(
  OUTPUT ${ISF_RAA_BC}
  COMMAND ${ISF_CLANG} -std=c11 -O2 ${ISF_KERNEL_C_FLAGS} -fPIC -emit-llvm
          -I${CMAKE_CURRENT_SOURCE_DIR}/include -c ${CMAKE_CURRENT_SOURCE_DIR}/raa.c -o ${ISF_RAA_BC}
  DEPENDS raa.c include/isf/raa.h
  COMMENT "Compiling the rAA rules to LLVM bitcode"
  VERBATIM)
add_custom_target(isf_raa_bitcode DEPENDS ${ISF_RAA_BC})
