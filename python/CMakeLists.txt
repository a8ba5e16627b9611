# The Python package (docs/python.md): lightwell._lightwell, pybind11 bindings over the
# libraries, and the Python layer of python/lightwell. The build tree holds it as an
# importable package (build/python/lightwell, with the tests' PYTHONPATH); `pip install .`
# builds and installs it through scikit-build-core (pyproject.toml), the executable with it.
if(NOT DEFINED Python_EXECUTABLE AND NOT DEFINED SKBUILD AND EXISTS /usr/bin/python3)
  # Debian's interpreter, which has numpy and pytest from scripts/setup; pip names its own.
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "lightwell: no Python package (pybind11 ${pybind11_FOUND}, Python ${Python_FOUND}: scripts/setup installs them)")
  set(LIGHTWELL_HAVE_PYTHON FALSE PARENT_SCOPE)
  return()
endif()
set(LIGHTWELL_HAVE_PYTHON TRUE PARENT_SCOPE)
set(LIGHTWELL_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)

set(package_dir ${CMAKE_BINARY_DIR}/python/lightwell)
# NO_EXTRAS: no link-time optimisation, which would re-optimise the static libraries at every
# link for nothing (they are -O3 already); symbols stay hidden as pybind11 wants.
pybind11_add_module(lightwell_python MODULE NO_EXTRAS src/module.cpp src/render_bindings.cpp)
set_target_properties(lightwell_python PROPERTIES OUTPUT_NAME _lightwell LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(lightwell_python PRIVATE lightwell::viewer TBB::tbb lightwell_warnings)
# The libraries' symbols stay inside the module, so that another extension that links its own
# Embree or OpenMesh cannot clash with them.
target_link_options(lightwell_python PRIVATE -Wl,--exclude-libs,ALL)
target_compile_definitions(lightwell_python PRIVATE LIGHTWELL_VERSION="${PROJECT_VERSION}")

# The Python layer, copied beside the module whenever it changes.
set(py_sources __init__.py _errors.py _lightwell.pyi py.typed)
set(py_outputs)
foreach(f ${py_sources})
  add_custom_command(OUTPUT ${package_dir}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/lightwell/${f} ${package_dir}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lightwell/${f})
  list(APPEND py_outputs ${package_dir}/${f})
endforeach()
add_custom_target(lightwell_python_files ALL DEPENDS ${py_outputs})
add_dependencies(lightwell_python lightwell_python_files)

# Installed (component python): the package, and the executable that batches run, which pip
# puts in the environment's scripts (bin/lightwell), and a plain install in lightwell/bin.
list(TRANSFORM py_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/lightwell/)
install(TARGETS lightwell_python LIBRARY DESTINATION lightwell COMPONENT python)
install(FILES ${py_sources} DESTINATION lightwell COMPONENT python)
if(SKBUILD)
  install(TARGETS lightwell RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR} COMPONENT python)
else()
  install(TARGETS lightwell RUNTIME DESTINATION lightwell/bin COMPONENT python)
endif()
