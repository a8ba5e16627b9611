# lightwell::viewer — radiosities to pictures. VTK and OpenImageIO stay inside src/.
add_library(lightwell_viewer src/version.cpp)
add_library(lightwell::viewer ALIAS lightwell_viewer)
target_include_directories(lightwell_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lightwell_viewer
  PUBLIC lightwell::solver
  PRIVATE OpenImageIO::OpenImageIO VTK::RenderingCore VTK::RenderingOpenGL2 lightwell_warnings)

# The interactive viewer (`lightwell view`, docs/viewer.md). Xlib checks the display before
# VTK opens it: Debian's VTK aborts on a missing one.
find_package(X11 REQUIRED)
target_sources(lightwell_viewer PRIVATE src/view.cpp src/offscreen.cpp src/view_colour.cpp src/view_grids.cpp src/view_scene.cpp src/view_style.cpp)
target_link_libraries(lightwell_viewer PRIVATE VTK::RenderingUI VTK::InteractionStyle VTK::RenderingAnnotation VTK::RenderingFreeType VTK::IOImage X11::X11)
# Isolux plans (plan.h, `lightwell plot`): VTK's filters lay them out, SVG and PNG draw them.
target_sources(lightwell_viewer PRIVATE src/plan.cpp src/plan_svg.cpp src/plan_png.cpp)
target_link_libraries(lightwell_viewer PRIVATE VTK::FiltersCore VTK::FiltersGeneral VTK::FiltersModeling)
set_source_files_properties(src/plan.cpp PROPERTIES COMPILE_DEFINITIONS LIGHTWELL_VERSION="${PROJECT_VERSION}")
# The final ray-traced pass (render.h): Whitted tracing over the baked radiosities, images.
target_sources(lightwell_viewer PRIVATE src/render.cpp src/render_frame.cpp src/render_optics.cpp src/render_image.cpp src/render_luminaires.cpp)
target_link_libraries(lightwell_viewer PRIVATE lightwell_parallel)
lightwell_precompile(lightwell_viewer <Eigen/Core> <Eigen/Geometry> <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
  <tbb/parallel_for.h>)
# Images name the version that wrote them (the EXR's and PNG's Software attribute).
set_source_files_properties(src/render_image.cpp PROPERTIES COMPILE_DEFINITIONS LIGHTWELL_VERSION="${PROJECT_VERSION}")
