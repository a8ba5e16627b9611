# The validation report (docs/validation.md): every analytic and reference case. ctest checks
# that the committed table still matches a fresh run within each row's tolerance.
add_executable(lightwell_validate validate.cpp daylight_rows.cpp)
target_include_directories(lightwell_validate PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(lightwell_validate PRIVATE lightwell::viewer nlohmann_json::nlohmann_json lightwell_warnings)
target_compile_definitions(lightwell_validate PRIVATE
  LIGHTWELL_DATA_DIR="${LIGHTWELL_DATA_DIR}" LIGHTWELL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  LIGHTWELL_REFERENCE_DIR="${CMAKE_SOURCE_DIR}/tests/reference")
add_test(NAME validation_matches_committed_table
         COMMAND lightwell_validate --check ${CMAKE_SOURCE_DIR}/docs/validation.json)
# COST: the longest test (about 5 minutes) starts first, so that the others run beside it.
# Under a sanitizer it takes many times as long (ASan: the furnace section 304 s against 11 s).
set(validation_timeout 900)
if(LIGHTWELL_SANITIZE)
  set(validation_timeout 5400)
endif()
set_tests_properties(validation_matches_committed_table PROPERTIES TIMEOUT ${validation_timeout} COST 100000)
