find_package(GTest REQUIRED)
include(GoogleTest)

# Test data: bundled scenes and the shared reference folder.
set(LIGHTWELL_DATA_DIR ${CMAKE_SOURCE_DIR}/data)

function(lightwell_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main lightwell_warnings)
  # The tests' own code only drives the libraries, which keep their -O3: -O1 compiles it in
  # about 60 % of the time (16.6 s against 9.9 s for annual_test.cpp), a minute off CI's build.
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  target_compile_definitions(${name} PRIVATE
    LIGHTWELL_DATA_DIR="${LIGHTWELL_DATA_DIR}"
    LIGHTWELL_REFERENCE_DIR="${CMAKE_SOURCE_DIR}/tests/reference"
    LIGHTWELL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    LIGHTWELL_BINARY="$<TARGET_FILE:lightwell>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(meshing)
add_subdirectory(solver)
add_subdirectory(viewer)
add_subdirectory(app)
add_subdirectory(validation)
if(LIGHTWELL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
