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
# lw_parallel.h: TBB's parallel loops, with the hand-offs ThreadSanitizer needs annotated.
# Private to the three libraries, which link it PRIVATE: TBB stays out of public headers.
add_library(lightwell_parallel INTERFACE)
target_include_directories(lightwell_parallel INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src/parallel)
target_link_libraries(lightwell_parallel INTERFACE TBB::tbb)
target_include_directories(lightwell_meshing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lightwell_meshing
  PUBLIC Eigen3::Eigen OpenMeshCore
  PRIVATE CGAL::CGAL lightwell_parallel nlohmann_json::nlohmann_json assimp::assimp tinyobjloader::tinyobjloader_double
          VTK::CommonCore VTK::CommonDataModel VTK::IOXML lightwell_warnings)
target_compile_definitions(lightwell_meshing PUBLIC _USE_MATH_DEFINES)
lightwell_precompile(lightwell_meshing <Eigen/Core> <Eigen/Geometry> <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
  <nlohmann/json.hpp> <tbb/parallel_for.h>)
# CGAL's one translation unit brings its own world of headers (and its own Eigen use).
set_source_files_properties(src/refine_cgal.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
# The geometry kernels that the fuzz corpora's replay spends its time in stay optimised in an
# unoptimised sanitizer build (scripts/test --sanitize --ci builds -O0): CGAL's templates run
# about ten times slower without inlining.
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type)
if(LIGHTWELL_SANITIZE AND "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type}}" MATCHES "-O0")
  set_source_files_properties(src/refine_cgal.cpp src/patch_mesh.cpp src/polygon_cut.cpp src/overlaps.cpp
    PROPERTIES COMPILE_OPTIONS -O1)
endif()
