add_executable(lightwell main.cpp cmd_mesh.cpp cmd_solve.cpp cmd_batch.cpp batch_process.cpp batch_ranks.cpp batch_mpi.cpp
                         batch.cpp sha256.cpp cmd_view.cpp cmd_render.cpp cmd_plot.cpp)
target_link_libraries(lightwell PRIVATE lightwell::viewer CLI11::CLI11 TBB::tbb nlohmann_json::nlohmann_json OpenSSL::Crypto lightwell_warnings)
# app/ is the command line's glue: options, manifests, hashes and files. Its time goes into
# CLI11's and nlohmann::json's templates, whose -O3 code buys nothing here; -O1 compiles it in
# about 60 % of the time (36 s against 62 s for cmd_solve.cpp). The libraries keep their -O3.
target_compile_options(lightwell PRIVATE $<$<CONFIG:Release>:-O1>)
# The one place the version is written (project() in the top CMakeLists.txt): --version
# prints it, and a batch's inputs hash holds it, so that another version solves again.
target_compile_definitions(lightwell PRIVATE LIGHTWELL_VERSION="${PROJECT_VERSION}")
set_target_properties(lightwell PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# `lightwell batch` across machines (batch_ranks.cpp) when launched by mpirun or srun. Only
# batch_mpi.cpp sees MPI; without it, the batch runs on one machine, as always.
set(have_mpi FALSE)
if(LIGHTWELL_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    set(have_mpi TRUE)
    target_compile_definitions(lightwell PRIVATE LIGHTWELL_HAVE_MPI)
    target_link_libraries(lightwell PRIVATE MPI::MPI_C)
    message(STATUS "lightwell batch: MPI ${MPI_C_VERSION}, mpiexec ${MPIEXEC_EXECUTABLE}")
  else()
    message(STATUS "lightwell batch: no MPI found; batches run on one machine")
  endif()
endif()
set(LIGHTWELL_HAVE_MPI ${have_mpi} PARENT_SCOPE)
set(LIGHTWELL_MPIEXEC "${MPIEXEC_EXECUTABLE}" PARENT_SCOPE)
