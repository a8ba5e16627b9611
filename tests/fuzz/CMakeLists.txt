# Fuzz targets for every reader of outside bytes (docs/hardening.md). The targets' code is
# built once; the replay driver runs it in the normal build (ctest replays corpus/ and
# regressions/), and with LIGHTWELL_FUZZ (clang; scripts/fuzz) one libFuzzer binary a target.
set(LIGHTWELL_FUZZ_TARGETS obj mtl ply off hbjson gltf scene manifest lwb ies ldt epw)

add_library(lightwell_fuzz_targets OBJECT fuzz_support.cpp targets.cpp
  ${CMAKE_SOURCE_DIR}/app/batch.cpp ${CMAKE_SOURCE_DIR}/app/sha256.cpp)
target_link_libraries(lightwell_fuzz_targets PUBLIC lightwell::solver nlohmann_json::nlohmann_json OpenSSL::Crypto lightwell_warnings)
target_compile_definitions(lightwell_fuzz_targets PRIVATE LIGHTWELL_DATA_DIR="${LIGHTWELL_DATA_DIR}"
  LIGHTWELL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  LIGHTWELL_VERSION="${PROJECT_VERSION}")
target_compile_options(lightwell_fuzz_targets PRIVATE $<$<CONFIG:Release>:-O1>)

add_executable(lightwell_fuzz_replay replay_main.cpp)
target_link_libraries(lightwell_fuzz_replay PRIVATE lightwell_fuzz_targets)

foreach(t IN LISTS LIGHTWELL_FUZZ_TARGETS)
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
  endif()
  if(t STREQUAL "epw")
    list(APPEND inputs ${CMAKE_SOURCE_DIR}/data/weather/tmy_45.000_8.000_2005_2016.epw)  # a whole year
  endif()
  add_test(NAME fuzz_replay.${t} COMMAND lightwell_fuzz_replay ${t} ${inputs})
endforeach()

if(LIGHTWELL_FUZZ)
  foreach(t IN LISTS LIGHTWELL_FUZZ_TARGETS)
    add_executable(lightwell_fuzz_${t} libfuzzer_main.cpp)
    target_compile_definitions(lightwell_fuzz_${t} PRIVATE LW_FUZZ_NAME="${t}")
    target_link_libraries(lightwell_fuzz_${t} PRIVATE lightwell_fuzz_targets)
    target_link_options(lightwell_fuzz_${t} PRIVATE -fsanitize=fuzzer)
    set_target_properties(lightwell_fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  endforeach()
endif()
