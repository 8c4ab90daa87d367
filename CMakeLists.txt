cmake_minimum_required(VERSION 3.25)
project(isf VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# -O2 without NDEBUG: internal invariants stay checked in every build.
set(CMAKE_C_FLAGS_RELEASE "-O2")
set(CMAKE_CXX_FLAGS_RELEASE "-O2")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Warnings for the project's own code; exhaustive switches over opcodes are errors.
set(ISF_WARNINGS -Wall -Wextra -Wno-unused-parameter -Werror=switch -Werror=return-type)

# Robustness builds (off by default; see docs/fuzzing.md).
#   ISF_SANITIZE  AddressSanitizer + UndefinedBehaviorSanitizer on all of the project's code (make test-sanitize)
#   ISF_TSAN      ThreadSanitizer on all of the project's code (make test-tsan)
#   ISF_FUZZ      libFuzzer targets in tests/fuzz (clang only; make fuzz), the project's code built with
#                 -fsanitize=fuzzer-no-link,address,undefined
option(ISF_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(ISF_TSAN "Build with -fsanitize=thread (make test-tsan)" OFF)
option(ISF_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(ISF_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ISF_FUZZ needs clang (CC=clang-19 CXX=clang++-19)")
endif()
if(ISF_SANITIZE OR ISF_FUZZ)
  set(ISF_SAN_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  if(ISF_FUZZ)
    list(APPEND ISF_SAN_FLAGS -fsanitize=fuzzer-no-link)
  endif()
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # clang's -fsanitize=function checks a signature word stored before every function called through a
    # pointer; the JIT's kernels have none (the check reads the page before them and faults).
    list(APPEND ISF_SAN_FLAGS -fno-sanitize=function)
  endif()
  add_compile_options(${ISF_SAN_FLAGS} -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ISF_TSAN)
  if(ISF_SANITIZE OR ISF_FUZZ)
    message(FATAL_ERROR "ISF_TSAN does not combine with ISF_SANITIZE or ISF_FUZZ")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
endif()

# ---- Dependencies (all from Debian packages; scripts/setup.sh installs them) ----
find_package(LLVM 19.1 REQUIRED CONFIG HINTS /usr/lib/llvm-19/lib/cmake/llvm)

find_package(OpenImageIO CONFIG QUIET)
if(TARGET OpenImageIO::OpenImageIO)
  # Debian's config lists /usr/include/opencv4, which does not exist: filter it out.
  get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
  if(_oiio_inc)
    list(FILTER _oiio_inc EXCLUDE REGEX "opencv")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_inc}")
  endif()
else()
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
  add_library(OpenImageIO::OpenImageIO ALIAS PkgConfig::OIIO)
endif()

find_package(PNG REQUIRED)
find_package(Threads REQUIRED)

include(cmake/embed.cmake)

add_subdirectory(runtime)
add_subdirectory(lang)
add_subdirectory(compiler)
add_subdirectory(bench)

include(CTest)
if(BUILD_TESTING)
  find_package(Catch2 2 REQUIRED)
  include(Catch)
  add_subdirectory(tests)
  if(ISF_FUZZ)
    add_subdirectory(tests/fuzz)
  endif()
endif()

# Installation: shared libraries, the header, isfc, a CMake package and pkg-config files (package/).
add_subdirectory(package)
