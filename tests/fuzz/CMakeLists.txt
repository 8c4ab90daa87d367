# libFuzzer targets (ISF_FUZZ=ON, clang only; make fuzz / make fuzz-smoke; see docs/fuzzing.md).
# The project's code is built with -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists);
# the targets add libFuzzer's main.  Each target's regressions (tests/fuzz/regressions/<target>/) and
# seed corpus are replayed by ctest (label fuzz).
foreach(target fuzz_frontend fuzz_diff fuzz_vm)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE isf_compiler)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_options(${target} PRIVATE ${ISF_WARNINGS} -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)

  # Replays: every file is run once (libFuzzer with file arguments); a crash fails the test.
  set(_reg ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
  file(GLOB _reg_files CONFIGURE_DEPENDS ${_reg}/*)
  list(FILTER _reg_files EXCLUDE REGEX "README")
  if(_reg_files)
    add_test(NAME ${target}_regressions COMMAND ${target} ${_reg_files})
    set_tests_properties(${target}_regressions PROPERTIES LABELS fuzz)
  endif()
  add_test(NAME ${target}_corpus COMMAND ${target} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set_tests_properties(${target}_corpus PROPERTIES LABELS fuzz)
endforeach()
