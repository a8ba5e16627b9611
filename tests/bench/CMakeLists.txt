# Benchmarks: plain executables that print their figures (not run by ctest).
add_executable(bench_form_factors bench_form_factors.cpp)
target_link_libraries(bench_form_factors PRIVATE lightwell::solver TBB::tbb lightwell_warnings)
target_compile_definitions(bench_form_factors PRIVATE LIGHTWELL_DATA_DIR="${LIGHTWELL_DATA_DIR}")

add_executable(bench_solve bench_solve.cpp)
target_link_libraries(bench_solve PRIVATE lightwell::solver lightwell_warnings)
target_compile_definitions(bench_solve PRIVATE LIGHTWELL_DATA_DIR="${LIGHTWELL_DATA_DIR}")

# Render benchmark: the final pass over the specular Cornell Box against raw Embree rates.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE lightwell::viewer TBB::tbb lightwell_warnings)
target_compile_definitions(bench_render PRIVATE LIGHTWELL_DATA_DIR="${LIGHTWELL_DATA_DIR}")

# Hierarchical against the dense methods (issue 11): `lightwell solve` child processes.
add_executable(bench_hierarchical bench_hierarchical.cpp)
target_link_libraries(bench_hierarchical PRIVATE nlohmann_json::nlohmann_json lightwell_warnings)
target_compile_definitions(bench_hierarchical PRIVATE LIGHTWELL_DATA_DIR="${LIGHTWELL_DATA_DIR}"
                                                     LIGHTWELL_BINARY="$<TARGET_FILE:lightwell>")
add_dependencies(bench_hierarchical lightwell)

# Annual daylight (issue 17): the year against one direct solve, and the coefficients against
# direct solves of chosen hours.
add_executable(bench_annual bench_annual.cpp)
target_link_libraries(bench_annual PRIVATE lightwell::solver lightwell_warnings)
target_compile_definitions(bench_annual PRIVATE LIGHTWELL_DATA_DIR="${LIGHTWELL_DATA_DIR}")
