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
add_executable(hr_rowsum_exp hr_rowsum_exp.cpp)
target_include_directories(hr_rowsum_exp PRIVATE ${CMAKE_SOURCE_DIR}/solver/src)
target_link_libraries(hr_rowsum_exp PRIVATE lightwell::solver lightwell_warnings)
add_executable(hr_mc_exp hr_mc_exp.cpp)
target_link_libraries(hr_mc_exp PRIVATE lightwell::solver lightwell_warnings)
add_executable(hr_compare_exp hr_compare_exp.cpp)
target_include_directories(hr_compare_exp PRIVATE ${CMAKE_SOURCE_DIR}/solver/src)
target_link_libraries(hr_compare_exp PRIVATE lightwell::solver lightwell_warnings)
