# The compiler: lowering, passes, interpreter, LLVM code generation and JIT, and the isfc driver.
# Only codegen.cpp, jit.cpp and aot.cpp include LLVM headers.
add_library(isf_compiler STATIC
  graph.cpp lower.cpp prune.cpp pipeline.cpp interp.cpp interval.cpp frontend.cpp
  passes/fold.cpp passes/simplify.cpp passes/cse.cpp passes/dce.cpp passes/balance.cpp passes/lod.cpp
  codegen.cpp jit.cpp aot.cpp api.cpp)
target_include_directories(isf_compiler PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/compiler
  PRIVATE ${PROJECT_SOURCE_DIR}/runtime/internal) # (api.cpp: the C API's internals)
target_compile_options(isf_compiler PRIVATE ${ISF_WARNINGS})
target_link_libraries(isf_compiler PUBLIC isf_lang isf_runtime Threads::Threads)

# LLVM: the shared libLLVM, headers as SYSTEM (quiet), only for the three files that use them.
target_include_directories(isf_compiler SYSTEM PRIVATE ${LLVM_INCLUDE_DIRS})
separate_arguments(ISF_LLVM_DEFS NATIVE_COMMAND ${LLVM_DEFINITIONS})
set_source_files_properties(codegen.cpp jit.cpp aot.cpp PROPERTIES COMPILE_OPTIONS "${ISF_LLVM_DEFS}")
target_link_libraries(isf_compiler PRIVATE LLVM)

# Image files (isfc, and the tests' golden images).  OpenImageIO is in a module loaded on first use; PNG
# and PFM are written without it.
add_library(isf_oiio MODULE driver/oiio_module.cpp)
target_compile_options(isf_oiio PRIVATE ${ISF_WARNINGS})
target_link_libraries(isf_oiio PRIVATE OpenImageIO::OpenImageIO)
set_target_properties(isf_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR} CXX_VISIBILITY_PRESET hidden)
add_library(isf_image STATIC driver/image_io.cpp)
target_include_directories(isf_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/driver)
target_compile_options(isf_image PRIVATE ${ISF_WARNINGS})
target_compile_definitions(isf_image PRIVATE ISF_OIIO_MODULE_BUILD="$<TARGET_FILE:isf_oiio>"
  ISF_OIIO_MODULE_INSTALL="${CMAKE_INSTALL_PREFIX}/lib/isf/libisf_oiio.so")
target_link_libraries(isf_image PUBLIC ${CMAKE_DL_LIBS} Threads::Threads PRIVATE isf_runtime PNG::PNG)
target_include_directories(isf_image PRIVATE ${PROJECT_SOURCE_DIR}/runtime/internal) # (the runtime's AOV scaling)
add_dependencies(isf_image isf_oiio)

# The preview window (SDL2, on a thread of its own); without SDL2 the same file builds to stubs that say so.
add_library(isf_window STATIC driver/window.cpp)
target_include_directories(isf_window PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/driver)
target_compile_options(isf_window PRIVATE ${ISF_WARNINGS})
target_link_libraries(isf_window PUBLIC Threads::Threads)
find_package(SDL2 CONFIG QUIET)
if(TARGET SDL2::SDL2)
  target_link_libraries(isf_window PRIVATE SDL2::SDL2 ${CMAKE_DL_LIBS})
  target_compile_definitions(isf_window PRIVATE ISF_HAVE_SDL2=1)
else()
  message(STATUS "SDL2 not found (libsdl2-dev): isfc is built without the preview window")
endif()

# The REPL's session model (definitions replaced by name, kept in dependency order): its own library,
# so that the unit tests reach it.
add_library(isf_session STATIC driver/session.cpp)
target_include_directories(isf_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/driver)
target_compile_options(isf_session PRIVATE ${ISF_WARNINGS})
target_link_libraries(isf_session PUBLIC isf_lang)

# Line editing and history for isfc repl: libedit (Debian libedit-dev, BSD licence).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBEDIT REQUIRED IMPORTED_TARGET libedit)

add_executable(isfc driver/isfc.cpp driver/cli.cpp driver/render.cpp driver/compare.cpp driver/import.cpp driver/compile.cpp driver/preview.cpp
  driver/live.cpp driver/repl.cpp)
target_link_libraries(isfc PRIVATE isf_compiler isf_image isf_session PkgConfig::LIBEDIT)
target_include_directories(isfc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/driver)
target_compile_options(isfc PRIVATE ${ISF_WARNINGS})
set_target_properties(isfc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(isfc PRIVATE isf_window)
