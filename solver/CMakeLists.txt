# lightwell::solver — patches to radiosities. Embree stays inside src/.
add_library(lightwell_solver src/version.cpp)
add_library(lightwell::solver ALIAS lightwell_solver)
target_include_directories(lightwell_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lightwell_solver
  PUBLIC lightwell::meshing
  PRIVATE embree TBB::tbb lightwell_warnings)
