# Tests, one executable per kind; each kind is a CTest label (ctest -L property, ...).
#   unit      lexer, parser, resolution, lowering, passes, conformance of the JIT against the interpreter
#   property  soundness of the rAA rules and kernels (random cells, sampled points), gradients
#   error     tests/error/*.isf: each file carries its expected diagnostics in comments
#   cli       the isfc command line
function(isf_test_kind kind)
  add_executable(test_${kind} ${ARGN})
  target_link_libraries(test_${kind} PRIVATE Catch2::Catch2WithMain isf_compiler isf_image)
  target_compile_options(test_${kind} PRIVATE ${ISF_WARNINGS})
  target_include_directories(test_${kind} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${kind} PRIVATE
    ISF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ISF_BINARY_DIR="${PROJECT_BINARY_DIR}"
    ISFC_PATH="$<TARGET_FILE:isfc>")
  # --warn NoTests: a test whose name CTest cut (at a semicolon, say) matches nothing and fails
  catch_discover_tests(test_${kind} EXTRA_ARGS --warn NoTests PROPERTIES LABELS ${kind})
endfunction()

foreach(kind unit property error cli golden)
  file(GLOB _srcs CONFIGURE_DEPENDS ${kind}/*.cpp)
  if(_srcs)
    isf_test_kind(${kind} ${_srcs})
  endif()
endforeach()
if(TARGET test_cli)
  add_dependencies(test_cli isfc error_bench)
  target_link_libraries(test_cli PRIVATE isf_window)
endif()
# stress: numerical stress tests (tests/stress, docs/robustness.md), one executable registered twice:
# the cases tagged [fast] (label stress-fast: part of make test) and the others (label stress-full);
# ctest -L stress (a regular expression) selects both: make stress.  (One label each: Catch's
# discovery writes the properties unquoted, so a list of labels would not survive.)
file(GLOB _stress_srcs CONFIGURE_DEPENDS stress/*.cpp)
if(_stress_srcs)
  add_executable(test_stress ${_stress_srcs})
  target_link_libraries(test_stress PRIVATE Catch2::Catch2WithMain isf_compiler isf_image)
  target_compile_options(test_stress PRIVATE ${ISF_WARNINGS})
  target_include_directories(test_stress PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_stress PRIVATE ISF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  catch_discover_tests(test_stress TEST_SPEC "[fast]" EXTRA_ARGS --warn NoTests PROPERTIES LABELS stress-fast TIMEOUT 600)
  catch_discover_tests(test_stress TEST_SPEC "~[fast]" EXTRA_ARGS --warn NoTests PROPERTIES LABELS stress-full TIMEOUT 1800)
endif()
if(TARGET test_unit)
  target_link_libraries(test_unit PRIVATE isf_session) # the REPL's session model
endif()
if(TARGET isf_plot AND TARGET test_unit)
  target_link_libraries(test_unit PRIVATE isf_plot)
endif()
