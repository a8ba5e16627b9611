# lightwell::viewer — radiosities to pictures. VTK and OpenImageIO stay inside src/.
add_library(lightwell_viewer src/version.cpp)
add_library(lightwell::viewer ALIAS lightwell_viewer)
target_include_directories(lightwell_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lightwell_viewer
  PUBLIC lightwell::solver
  PRIVATE OpenImageIO::OpenImageIO VTK::RenderingCore VTK::RenderingOpenGL2 lightwell_warnings)
