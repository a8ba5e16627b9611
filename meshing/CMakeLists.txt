# lightwell::meshing — scenes to patches. CGAL stays inside refine_cgal.cpp.
add_library(lightwell_meshing
  src/scene.cpp
  src/scene_lights.cpp
  src/scene_sky.cpp
  src/sky.cpp
  src/sky_patches.cpp
  src/perez.cpp
  src/weather.cpp
  src/photometry.cpp
  src/photometry_ies.cpp
  src/photometry_ldt.cpp
  src/geometry_io.cpp
  src/hbjson_io.cpp
  src/assimp_io.cpp
  src/polygon_cut.cpp
  src/overlaps.cpp
  src/patch_mesh.cpp
  src/refine_cgal.cpp
  src/vtk_io.cpp
  src/progress.cpp
  src/machine.cpp)
add_library(lightwell::meshing ALIAS lightwell_meshing)
target_include_directories(lightwell_meshing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lightwell_meshing
  PUBLIC Eigen3::Eigen OpenMeshCore
  PRIVATE CGAL::CGAL TBB::tbb nlohmann_json::nlohmann_json assimp::assimp tinyobjloader::tinyobjloader_double
          VTK::CommonCore VTK::CommonDataModel VTK::IOXML lightwell_warnings)
target_compile_definitions(lightwell_meshing PUBLIC _USE_MATH_DEFINES)
