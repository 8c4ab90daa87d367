# The language: lexer, parser, AST, name resolution, built-ins, diagnostics, and the prelude.
isf_embed(${CMAKE_CURRENT_BINARY_DIR}/prelude_text.cpp isf_prelude_text ${CMAKE_CURRENT_SOURCE_DIR}/prelude.isf)
add_library(isf_lang STATIC
  source.cpp diagnostics.cpp lexer.cpp parser.cpp builtins.cpp resolve.cpp vm.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/prelude_text.cpp)
target_include_directories(isf_lang PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(isf_lang PRIVATE ${ISF_WARNINGS})
