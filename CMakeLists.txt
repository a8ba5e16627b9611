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

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LightwellDependencies)

# Warnings live in an INTERFACE target that every lightwell target links privately.
add_library(lightwell_warnings INTERFACE)
target_compile_options(lightwell_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)

add_subdirectory(meshing)
add_subdirectory(solver)
add_subdirectory(viewer)
add_subdirectory(app)

if(LIGHTWELL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
