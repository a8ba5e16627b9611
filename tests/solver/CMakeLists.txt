lightwell_test(form_factor_tests COST 30 form_factor_test.cpp)
target_include_directories(form_factor_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(form_factor_tests PRIVATE lightwell::solver TBB::tbb)

lightwell_test(radiosity_tests COST 30 radiosity_test.cpp)
target_include_directories(radiosity_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(radiosity_tests PRIVATE lightwell::solver)

lightwell_test(solve_cli_tests solve_cli_test.cpp)
target_link_libraries(solve_cli_tests PRIVATE nlohmann_json::nlohmann_json VTK::IOXML VTK::CommonDataModel)
add_dependencies(solve_cli_tests lightwell)

# Hierarchical radiosity: the hierarchy's invariants and the oracle's pieces (private
# headers), and the method against the dense solve and the closed forms.
lightwell_test(hierarchy_tests hierarchy_test.cpp)
target_include_directories(hierarchy_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support ${CMAKE_SOURCE_DIR}/solver/src)
target_link_libraries(hierarchy_tests PRIVATE lightwell::solver TBB::tbb)

lightwell_test(hierarchical_tests COST 60 hierarchical_test.cpp)
target_include_directories(hierarchical_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(hierarchical_tests PRIVATE lightwell::solver TBB::tbb)

# Photometric luminaires against closed forms and Radiance.
lightwell_test(luminaire_tests luminaire_test.cpp)
target_include_directories(luminaire_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(luminaire_tests PRIVATE lightwell::solver nlohmann_json::nlohmann_json)

# Real models solved: the Honeybee samples (tests/models) with their rooms lit, no leaks and
# open air boundaries; glTF/GLB/DAE like the equivalent OBJ; a model far from the origin.
lightwell_test(real_model_tests COST 60 real_models_test.cpp)
target_include_directories(real_model_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(real_model_tests PRIVATE lightwell::solver nlohmann_json::nlohmann_json)

# Thin glazing: visibility through panes, and light through them against closed forms.
lightwell_test(glazing_tests glazing_test.cpp)
target_include_directories(glazing_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(glazing_tests PRIVATE lightwell::solver)

# Daylight: skies, the sun's position, and the sky component through openings and glazing.
lightwell_test(daylight_tests daylight_test.cpp)
target_include_directories(daylight_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(daylight_tests PRIVATE lightwell::solver nlohmann_json::nlohmann_json)

# Annual daylight: the daylight coefficients against direct solves, the LM-83 metrics.
lightwell_test(annual_tests COST 90 annual_test.cpp)
target_include_directories(annual_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(annual_tests PRIVATE lightwell::solver)
