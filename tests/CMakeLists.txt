find_package(GTest REQUIRED)
include(GoogleTest)

# Test data: bundled scenes and the shared reference folder.
set(LIGHTWELL_DATA_DIR ${CMAKE_SOURCE_DIR}/data)

# One precompiled header for every test: GoogleTest, nlohmann::json and the standard
# library, parsed once instead of in each of some forty translation units. It takes 5.5 of
# batch_cli_test.cpp's 25.8 s; the targets reuse it (REUSE_FROM), since they share its flags.
add_library(lightwell_test_pch OBJECT support/pch.cpp)
target_link_libraries(lightwell_test_pch PRIVATE GTest::gtest nlohmann_json::nlohmann_json lightwell_warnings)
target_compile_options(lightwell_test_pch PRIVATE $<$<CONFIG:Release>:-O1>)
target_precompile_headers(lightwell_test_pch PRIVATE
  <gtest/gtest.h> <nlohmann/json.hpp> <algorithm> <cmath> <cstdio> <filesystem> <fstream> <functional> <map>
  <memory> <set> <sstream> <string> <vector>)

# Every output of the suite is scanned for NaN and Inf (support/scan_outputs.cpp): the tests
# keep what lightwell wrote in LIGHTWELL_SCAN_OUTPUTS (support/keep_outputs.h), which
# outputs.setup empties first and outputs.finite reads last, as ctest's fixture.
set(LIGHTWELL_SCAN_DIR ${CMAKE_BINARY_DIR}/test-outputs)
add_executable(lightwell_scan_outputs support/scan_outputs.cpp)
target_link_libraries(lightwell_scan_outputs PRIVATE lightwell::solver OpenImageIO::OpenImageIO VTK::IOXML
  nlohmann_json::nlohmann_json lightwell_warnings)
add_test(NAME outputs.setup COMMAND sh -c "rm -rf '${LIGHTWELL_SCAN_DIR}' && mkdir -p '${LIGHTWELL_SCAN_DIR}'")
set_tests_properties(outputs.setup PROPERTIES FIXTURES_SETUP lightwell_outputs)
add_test(NAME outputs.finite COMMAND lightwell_scan_outputs ${LIGHTWELL_SCAN_DIR})
set_tests_properties(outputs.finite PROPERTIES FIXTURES_CLEANUP lightwell_outputs)
# The scan can fail: one planted NaN or Inf in each of four formats, and four findings.
add_test(NAME outputs.scanner_finds_nan COMMAND lightwell_scan_outputs --keep ${CMAKE_CURRENT_SOURCE_DIR}/support/scan_fixture)
set_tests_properties(outputs.scanner_finds_nan PROPERTIES PASS_REGULAR_EXPRESSION ", 4 findings\n")

# Under ThreadSanitizer, a planted race in one of lightwell's parallel loops must be found
# (tests/sanitizers/tsan_canary.cpp): else the TSan subset could pass without checking.
if(LIGHTWELL_SANITIZE MATCHES "thread")
  add_executable(lightwell_tsan_canary sanitizers/tsan_canary.cpp)
  target_link_libraries(lightwell_tsan_canary PRIVATE lightwell_parallel)
  add_test(NAME sanitizer.tsan_finds_a_race COMMAND lightwell_tsan_canary)
  set_tests_properties(sanitizer.tsan_finds_a_race PROPERTIES
    PASS_REGULAR_EXPRESSION "ThreadSanitizer: data race [^\n]*tsan_canary.cpp:12")
endif()

# lightwell_test(NAME [COST SECONDS] SOURCES...). COST: about how long the binary's slowest
# tests take, so that ctest starts them first even in a fresh clone, which has no timings
# of earlier runs (CTestCostData.txt): else they come last and leave a core idle at the end.
function(lightwell_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "COST" "")
  set(ARGN ${arg_UNPARSED_ARGUMENTS})
  if(NOT arg_COST)
    set(arg_COST 0)
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main lightwell_warnings)
  # The tests' own code only drives the libraries, which keep their -O3: -O1 compiles it in
  # about 60 % of the time (16.6 s against 9.9 s for annual_test.cpp), a minute off CI's build.
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  target_precompile_headers(${name} REUSE_FROM lightwell_test_pch)
  target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE
    LIGHTWELL_DATA_DIR="${LIGHTWELL_DATA_DIR}"
    LIGHTWELL_REFERENCE_DIR="${CMAKE_SOURCE_DIR}/tests/reference"
    LIGHTWELL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    LIGHTWELL_BINARY="$<TARGET_FILE:lightwell>")
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES COST ${arg_COST} FIXTURES_REQUIRED lightwell_outputs
    ENVIRONMENT LIGHTWELL_SCAN_OUTPUTS=${LIGHTWELL_SCAN_DIR})
endfunction()

add_subdirectory(meshing)
add_subdirectory(solver)
add_subdirectory(viewer)
add_subdirectory(app)
add_subdirectory(validation)
add_subdirectory(fuzz)
if(LIGHTWELL_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The Python package (python/, docs/python.md): pytest, one ctest per file, on the module in
# the build tree and this build's executable. They keep their outputs for the scan, and so
# require its fixture, which also puts them among the tests ctest starts first by COST (it
# runs the tests that a fixture's cleanup waits for before the others).
if(LIGHTWELL_HAVE_PYTHON)
  set(py_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "LIGHTWELL_EXECUTABLE=$<TARGET_FILE:lightwell>"
    "LIGHTWELL_SCAN_OUTPUTS=${LIGHTWELL_SCAN_DIR}")
  # Under a sanitizer the module needs its runtime loaded before anything else: the Python
  # interpreter is not built with it, so the runtime is preloaded. LeakSanitizer is off there:
  # it would report the interpreter's own allocations, which live until exit.
  if(LIGHTWELL_SANITIZE)
    set(py_preload "")
    foreach(pair IN ITEMS address:asan undefined:ubsan thread:tsan)
      string(REPLACE ":" ";" pair "${pair}")
      list(GET pair 0 kind)
      list(GET pair 1 rt)
      if(LIGHTWELL_SANITIZE MATCHES "${kind}")
        execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=lib${rt}.so
          OUTPUT_VARIABLE rt_path OUTPUT_STRIP_TRAILING_WHITESPACE)
        list(APPEND py_preload "${rt_path}")
      endif()
    endforeach()
    list(JOIN py_preload ":" py_preload)
    list(APPEND py_env "LD_PRELOAD=${py_preload}"
      "ASAN_OPTIONS=detect_leaks=0:strict_string_checks=1:detect_stack_use_after_return=1")
  endif()
  foreach(t solve arrays render api plot)
    add_test(NAME python.${t} COMMAND ${LIGHTWELL_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
      ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${t}.py)
    set_tests_properties(python.${t} PROPERTIES ENVIRONMENT "${py_env}" COST 30 FIXTURES_REQUIRED lightwell_outputs)
  endforeach()
  # `pip install .` into a new virtual environment, then the package and its executable used
  # from there: a build of the libraries of its own (build/pip, about 10 minutes on two cores
  # in a fresh clone), started among the first. Not in a sanitizer build: pip builds its own
  # copy without the sanitizer, so nothing the test runs would be checked.
  if(NOT LIGHTWELL_SANITIZE)
    add_test(NAME python.pip_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python/pip_install.sh
      ${LIGHTWELL_PYTHON_EXECUTABLE} ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/pip-venv)
    set_tests_properties(python.pip_install PROPERTIES TIMEOUT 3600 COST 3000 FIXTURES_REQUIRED lightwell_outputs)
  endif()
endif()
