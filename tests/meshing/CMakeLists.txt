lightwell_test(meshing_tests scene_test.cpp meshing_test.cpp bad_input_test.cpp photometry_test.cpp hbjson_test.cpp
  geometry_test.cpp weather_test.cpp)
target_link_libraries(meshing_tests PRIVATE lightwell::meshing)
add_dependencies(meshing_tests lightwell)
target_include_directories(meshing_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)

# Assimp's formats (glTF, GLB, COLLADA, FBX) against the equivalent OBJ
# (assimp/make_fixtures.py writes the fixtures).
lightwell_test(assimp_tests assimp_test.cpp)
target_link_libraries(assimp_tests PRIVATE lightwell::meshing)
target_include_directories(assimp_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(assimp_tests PRIVATE LIGHTWELL_ASSIMP_FIXTURES="${CMAKE_SOURCE_DIR}/tests/meshing/assimp")
