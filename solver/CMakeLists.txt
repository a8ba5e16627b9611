# lightwell::solver — patches to radiosities. Embree stays inside src/.
add_library(lightwell_solver src/version.cpp)
add_library(lightwell::solver ALIAS lightwell_solver)
# The radiosity system, direct light, vertex radiosities, grids and the baked file.
target_sources(lightwell_solver PRIVATE src/radiosity.cpp src/lighting.cpp src/reconstruction.cpp src/luminaire_light.cpp src/baked_io.cpp
  src/timings.cpp
  src/sky_light.cpp)
# The solve job: a scene to its solution and its files (what `lightwell solve` writes).
target_sources(lightwell_solver PRIVATE src/solve_job.cpp src/solve_report.cpp)
target_include_directories(lightwell_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lightwell_solver
  PUBLIC lightwell::meshing
  PRIVATE embree lightwell_parallel nlohmann_json::nlohmann_json lightwell_warnings)
# Annual daylight: daylight coefficients through the hierarchy, and their outputs.
target_sources(lightwell_solver PRIVATE src/annual.cpp src/annual_io.cpp)
# Form factors: the ray engine (Embree) and the estimators over it.
target_sources(lightwell_solver PRIVATE src/ray_engine.cpp src/form_factors.cpp src/occluders.cpp)
# Hierarchical radiosity: the hierarchy, its links and their oracle, the solve, light through
# the hierarchy, and the leaves as a conforming mesh.
target_sources(lightwell_solver PRIVATE src/hierarchy.cpp src/links.cpp src/link_kernels.cpp src/transport.cpp src/hierarchical.cpp
  src/hierarchical_lighting.cpp src/leaf_mesh.cpp)
lightwell_precompile(lightwell_solver <Eigen/Core> <Eigen/Geometry> <Eigen/Dense>
  <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh> <nlohmann/json.hpp> <tbb/parallel_for.h>)
