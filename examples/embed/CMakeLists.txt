# The embedding example, built as a project of its own against an installed isf (README.md):
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-embed
# render     compiles a .isf file at run time: libisf (isf::isf), which needs LLVM's shared library
# render_aot links surface.isf compiled ahead of time by the installed isfc: libisf_runtime
#            (isf::runtime) alone, no LLVM
cmake_minimum_required(VERSION 3.20)
project(isf_embed_example C)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)

find_package(isf 0.1 REQUIRED)

add_executable(render render.c)
target_link_libraries(render PRIVATE isf::isf)

# isf::isfc is the installed compiler (also in the variable isf_ISFC).
set(surface_object ${CMAKE_CURRENT_BINARY_DIR}/surface.o)
add_custom_command(OUTPUT ${surface_object}
  COMMAND isf::isfc compile ${CMAKE_CURRENT_SOURCE_DIR}/surface.isf -o ${surface_object} --name surface_example -q
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/surface.isf isf::isfc
  COMMENT "isfc compile surface.isf"
  VERBATIM)
add_executable(render_aot render_aot.c ${surface_object})
target_link_libraries(render_aot PRIVATE isf::runtime)
