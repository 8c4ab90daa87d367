# The installed isf (cmake --install BUILD [--prefix DIR]): isfc, the shared libraries and the header,
# a CMake package and pkg-config files.  examples/embed/ is a program built against it, and
# tests/cli/install_test.cpp installs it into a temporary prefix and builds that program there.
#
#   bin/isfc
#   include/isf/isf.h                      the C API (self-contained; the other headers stay private)
#   LIBDIR/libisf_runtime.so               the C API without the compile functions: m and libc only,
#                                          no LLVM, nothing C++ (for `isfc compile` objects)
#   LIBDIR/libisf.so                       the whole C API: the runtime, the compiler and the JIT;
#                                          needs libLLVM (shared)
#   lib/isf/libisf_oiio.so                 isfc's OpenImageIO module
#   LIBDIR/cmake/isf/                      find_package(isf): isf::isf, isf::runtime, isf::isfc
#   LIBDIR/pkgconfig/isf.pc, isf-runtime.pc
#
# (LIBDIR is GNUInstallDirs' CMAKE_INSTALL_LIBDIR: lib, or lib/<multiarch> for the prefix /usr.)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---- The shared libraries ----
# Built from the objects of the static libraries (the same files, compiled once, position-independent:
# CMAKE_POSITION_INDEPENDENT_CODE), every object linked in, as a whole archive would be: nothing inside a
# library calls most of the API.  isf.map exports the isf_ names only.
set(ISF_VERSION_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/isf.map)
# Installed binaries keep their run path to libLLVM (/usr/lib/llvm-19/lib), the same as in the build
# tree: built with it, so that installing leaves them as they are.  (A run path rewritten at install
# gets a trailing ':' in the build tree, an empty entry, which the loader takes for the current
# directory.)
function(isf_keep_rpath target)
  set_target_properties(${target} PROPERTIES INSTALL_RPATH_USE_LINK_PATH ON BUILD_WITH_INSTALL_RPATH ON)
endfunction()
function(isf_shared_library target)
  target_link_options(${target} PRIVATE "LINKER:--version-script=${ISF_VERSION_SCRIPT}")
  if(NOT (ISF_SANITIZE OR ISF_FUZZ)) # (the sanitizers' runtime comes with the executable)
    target_link_options(${target} PRIVATE "LINKER:--no-undefined")
  endif()
  target_include_directories(${target} INTERFACE
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/runtime/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${target} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
    LINK_DEPENDS ${ISF_VERSION_SCRIPT})
  isf_keep_rpath(${target})
endfunction()

# The batch rules' object when clang compiled it (runtime/CMakeLists.txt): not in $<TARGET_OBJECTS>.
if(ISF_LANES_OBJECT)
  set_source_files_properties(${ISF_LANES_OBJECT} PROPERTIES EXTERNAL_OBJECT TRUE GENERATED TRUE)
endif()

# libisf_runtime.so: the C runtime alone.  (m: an object of `isfc compile` calls libm, so consumers
# of isf::runtime link it too.)
add_library(isf_runtime_shared SHARED $<TARGET_OBJECTS:isf_runtime> ${ISF_LANES_OBJECT})
target_link_libraries(isf_runtime_shared PUBLIC m PRIVATE Threads::Threads)
set_target_properties(isf_runtime_shared PROPERTIES OUTPUT_NAME isf_runtime EXPORT_NAME runtime LINKER_LANGUAGE C)
isf_shared_library(isf_runtime_shared)

# libisf.so: the runtime, the compiler (compiler/api.cpp: isf_surface_compile) and the language.
add_library(isf_shared SHARED $<TARGET_OBJECTS:isf_runtime> ${ISF_LANES_OBJECT} $<TARGET_OBJECTS:isf_compiler>)
target_link_libraries(isf_shared PUBLIC m PRIVATE isf_lang LLVM Threads::Threads)
set_target_properties(isf_shared PROPERTIES OUTPUT_NAME isf EXPORT_NAME isf LINKER_LANGUAGE CXX)
isf_shared_library(isf_shared)

# ---- Installation ----
isf_keep_rpath(isfc)
install(TARGETS isfc EXPORT isfTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS isf_runtime_shared isf_shared EXPORT isfTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${PROJECT_SOURCE_DIR}/runtime/include/isf/isf.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/isf)

# isfc looks for its OpenImageIO module in its own ../lib/isf, then at ISF_OIIO_MODULE_INSTALL
# (compiler/CMakeLists.txt: the configured prefix's lib/isf).  It is isfc's plug-in, not a library to
# link with, so it stays in lib/isf even where CMAKE_INSTALL_LIBDIR is lib/<multiarch>: then both
# lookups find it, in the configured prefix and in another given to cmake --install.
set(ISF_OIIO_MODULE_DIR lib/isf)
get_target_property(_image_defs isf_image COMPILE_DEFINITIONS)
if(NOT "ISF_OIIO_MODULE_INSTALL=\"${CMAKE_INSTALL_PREFIX}/${ISF_OIIO_MODULE_DIR}/libisf_oiio.so\"" IN_LIST _image_defs)
  message(FATAL_ERROR "package/: ISF_OIIO_MODULE_INSTALL (compiler/CMakeLists.txt) is not "
    "${CMAKE_INSTALL_PREFIX}/${ISF_OIIO_MODULE_DIR}/libisf_oiio.so, where the module is installed")
endif()
install(TARGETS isf_oiio LIBRARY DESTINATION ${ISF_OIIO_MODULE_DIR})

# The CMake package.
set(ISF_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/isf)
install(EXPORT isfTargets NAMESPACE isf:: DESTINATION ${ISF_CMAKE_DIR})
configure_package_config_file(isfConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/isfConfig.cmake
  INSTALL_DESTINATION ${ISF_CMAKE_DIR} PATH_VARS CMAKE_INSTALL_BINDIR CMAKE_INSTALL_INCLUDEDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/isfConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/isfConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/isfConfigVersion.cmake
  DESTINATION ${ISF_CMAKE_DIR})

# The pkg-config files, relocatable: their prefix is relative to the file (${pcfiledir}), so that they
# hold in a prefix given to cmake --install as well.  (An absolute CMAKE_INSTALL_LIBDIR or INCLUDEDIR
# is written as it is.)
set(ISF_PC_DIR ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
if(IS_ABSOLUTE "${ISF_PC_DIR}")
  set(ISF_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH _up "/${ISF_PC_DIR}" "/")
  string(REGEX REPLACE "/$" "" _up "${_up}")
  set(ISF_PC_PREFIX "\${pcfiledir}/${_up}")
endif()
foreach(_dir LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${_dir}}")
    set(ISF_PC_${_dir} "${CMAKE_INSTALL_${_dir}}")
  else()
    set(ISF_PC_${_dir} "\${prefix}/${CMAKE_INSTALL_${_dir}}")
  endif()
endforeach()
foreach(_pc isf isf-runtime)
  configure_file(${_pc}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/${_pc}.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${_pc}.pc DESTINATION ${ISF_PC_DIR})
endforeach()

# tests/cli/install_test.cpp installs the build tree (everything installed must be built first) with
# this cmake, and builds examples/embed against it.
if(TARGET test_cli)
  add_dependencies(test_cli isf_runtime_shared isf_shared isf_oiio isfc)
  target_compile_definitions(test_cli PRIVATE ISF_CMAKE_COMMAND="${CMAKE_COMMAND}")
endif()
