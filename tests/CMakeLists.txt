# Tests, one executable per kind; each kind is a CTest label (ctest -L property, ...).
function(isf_test_kind kind)
  add_executable(test_${kind} ${ARGN})
  target_link_libraries(test_${kind} PRIVATE Catch2::Catch2WithMain ${ISF_TEST_LIBS})
  target_compile_options(test_${kind} PRIVATE ${ISF_WARNINGS})
  target_include_directories(test_${kind} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${kind} PRIVATE
    ISF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ISF_BINARY_DIR="${PROJECT_BINARY_DIR}")
  catch_discover_tests(test_${kind} PROPERTIES LABELS ${kind})
endfunction()

set(ISF_TEST_LIBS isf_runtime)
file(GLOB ISF_PROPERTY_TESTS CONFIGURE_DEPENDS property/*.cpp)
isf_test_kind(property ${ISF_PROPERTY_TESTS})
