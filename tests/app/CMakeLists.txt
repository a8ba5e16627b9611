# Tests of the lightwell executable's jobs (batch solves).

# `lightwell batch` end to end: the bundled building variants, broken scenes, a killed and
# resumed batch, an edited OBJ (about a minute on two cores).
lightwell_test(batch_cli_tests COST 80 batch_cli_test.cpp)
target_link_libraries(batch_cli_tests PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(batch_cli_tests lightwell)

# Determinism (1 and 2 threads give the same bytes) and crash safety (SIGKILL at several
# moments) of solve, render and batch.
lightwell_test(hardening_tests COST 60 hardening_test.cpp guards_test.cpp)
target_link_libraries(hardening_tests PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(hardening_tests lightwell)

# `lightwell daylight` end to end: daylight factors of a roof-lit room, and bad skies.
lightwell_test(daylight_cli_tests COST 50 daylight_cli_test.cpp)
target_link_libraries(daylight_cli_tests PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(daylight_cli_tests lightwell)

# `lightwell batch` under `mpirun -np 3` on this machine: the summary against the single
# process's, with and without a shared file system, a crashed solve, a stopped and a killed job.
if(LIGHTWELL_HAVE_MPI AND LIGHTWELL_MPIEXEC)
  lightwell_test(batch_mpi_tests COST 50 batch_mpi_test.cpp)
  target_link_libraries(batch_mpi_tests PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(batch_mpi_tests PRIVATE LIGHTWELL_MPIEXEC="${LIGHTWELL_MPIEXEC}")
  add_dependencies(batch_mpi_tests lightwell)
endif()
