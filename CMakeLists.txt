cmake_minimum_required(VERSION 3.20)
# VTK 9.1's package config needs the C language (MPI::MPI_C), hence C.
project(lightwell VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LIGHTWELL_BUILD_TESTS "Build lightwell's unit tests" ON)
option(LIGHTWELL_BUILD_BENCH "Build lightwell's benchmarks (tests/bench)" ON)
option(LIGHTWELL_MPI "lightwell batch over MPI, where MPI is found (docs/batch.md, Clusters)" ON)
# Hardening builds (docs/hardening.md): sanitizers for every target, and libFuzzer binaries.
set(LIGHTWELL_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined or thread (empty: none)")
option(LIGHTWELL_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; scripts/fuzz)" OFF)
if(LIGHTWELL_SANITIZE)
  # Every report is fatal, so that a test under a sanitizer fails where the fault is.
  add_compile_options(-fsanitize=${LIGHTWELL_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${LIGHTWELL_SANITIZE})
endif()
if(LIGHTWELL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LIGHTWELL_FUZZ needs clang (libFuzzer): scripts/fuzz configures it")
  endif()
  # Coverage for libFuzzer in every library the targets reach; the fuzz binaries link the
  # fuzzer's main (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LightwellDependencies)

# Warnings live in an INTERFACE target that every lightwell target links privately.
add_library(lightwell_warnings INTERFACE)
target_compile_options(lightwell_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)

# lightwell_precompile(TARGET HEADER...): a precompiled header of the standard library and the
# given external headers (Eigen, OpenMesh, TBB, nlohmann::json), which most of the target's
# translation units parse: scene.h alone costs 3.5 s of parsing for Eigen. Measured in a clean
# build on two cores (2026-12-17), the solver's and the viewer's save 29 s and 20 s of their
# 236 s and 106 s, the meshing library's about breaks even (its PCH takes 18 s to build);
# the app's cost more than they saved (CLI11 and json at -O1 are codegen, not parsing), and
# it has none.
function(lightwell_precompile target)
  target_precompile_headers(${target} PRIVATE
    <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdio> <cstdlib> <cstring>
    <filesystem> <fstream> <functional> <map> <memory> <mutex> <numeric> <optional> <set>
    <sstream> <stdexcept> <string> <unordered_map> <utility> <vector> ${ARGN})
endfunction()

add_subdirectory(meshing)
add_subdirectory(solver)
add_subdirectory(viewer)
add_subdirectory(app)
# The libraries are static, and the Python module links them into a shared object, so they
# are position-independent (the executables and tests keep -fPIE, which their shared
# precompiled header is built with).
set_target_properties(lightwell_meshing lightwell_solver lightwell_viewer PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The Python package (needs pybind11 and Python's headers; without them, none).
option(LIGHTWELL_PYTHON "Build the Python package (python/)" ON)
if(LIGHTWELL_PYTHON)
  add_subdirectory(python)
endif()

if(LIGHTWELL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
