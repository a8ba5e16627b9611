# The six packages of the design card, plus TBB, each from Debian 12's packages.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(CGAL REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML
             RenderingCore RenderingOpenGL2 InteractionStyle RenderingAnnotation FiltersCore FiltersModeling
             InteractionWidgets)
find_package(OpenImageIO REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(assimp REQUIRED)
find_package(CLI11 REQUIRED)
# SHA-256 of the batch's inputs (app/sha256.cpp).
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)

# Debian's OpenImageIO target names /usr/include/opencv4, which does not exist.
foreach(_oiio_target OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${_oiio_target})
    get_target_property(_dirs ${_oiio_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(_dirs)
      list(FILTER _dirs EXCLUDE REGEX "opencv4")
      set_target_properties(${_oiio_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_dirs}")
    endif()
  endif()
endforeach()

message(STATUS "lightwell: Eigen ${Eigen3_VERSION}, CGAL ${CGAL_VERSION}, Embree ${embree_VERSION}, "
               "VTK ${VTK_VERSION}, OpenImageIO ${OpenImageIO_VERSION}, TBB ${TBB_VERSION}")
