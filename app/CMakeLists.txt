add_executable(lightwell main.cpp cmd_mesh.cpp cmd_solve.cpp cmd_batch.cpp batch_process.cpp batch.cpp sha256.cpp cmd_view.cpp cmd_render.cpp)
target_link_libraries(lightwell PRIVATE lightwell::viewer CLI11::CLI11 TBB::tbb nlohmann_json::nlohmann_json lightwell_warnings)
# app/ is the command line's glue: options, manifests, hashes and files. Its time goes into
# CLI11's and nlohmann::json's templates, whose -O3 code buys nothing here; -O1 compiles it in
# about 60 % of the time (36 s against 62 s for cmd_solve.cpp). The libraries keep their -O3.
target_compile_options(lightwell PRIVATE $<$<CONFIG:Release>:-O1>)
set_target_properties(lightwell PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
