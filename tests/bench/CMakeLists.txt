# Benchmarks: plain executables that print their figures (not run by ctest).
add_executable(bench_form_factors bench_form_factors.cpp)
target_link_libraries(bench_form_factors PRIVATE lightwell::solver TBB::tbb lightwell_warnings)
target_compile_definitions(bench_form_factors PRIVATE LIGHTWELL_DATA_DIR="${LIGHTWELL_DATA_DIR}")
