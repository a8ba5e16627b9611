add_executable(lightwell main.cpp cmd_mesh.cpp)
target_link_libraries(lightwell PRIVATE lightwell::viewer CLI11::CLI11 lightwell_warnings)
set_target_properties(lightwell PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
