# The benchmark experiments of `hopperflow bench` (tools/lab/): runs of the DEM timed and compared,
# tables and plots written; a library above the engine and the sweeps, the command a thin front.
set(HOPPERFLOW_LAB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../lab)
add_library(hopperflow_lab STATIC
  ${HOPPERFLOW_LAB_DIR}/shared.cpp
  ${HOPPERFLOW_LAB_DIR}/accuracy.cpp
  ${HOPPERFLOW_LAB_DIR}/savings.cpp
  ${HOPPERFLOW_LAB_DIR}/scaling.cpp
  ${HOPPERFLOW_LAB_DIR}/stress.cpp
  ${HOPPERFLOW_LAB_DIR}/impact.cpp
  ${HOPPERFLOW_LAB_DIR}/profile.cpp
  ${HOPPERFLOW_LAB_DIR}/footprint.cpp)
target_include_directories(hopperflow_lab PUBLIC ${CMAKE_SOURCE_DIR}/tools)
target_link_libraries(hopperflow_lab PRIVATE hopperflow_options hopperflow_dem hopperflow_io hopperflow_render
                      hopperflow_sweeps nlohmann_json::nlohmann_json)

# The version source is written at every build (tools/hopperflow/version.cmake), so that the
# version a run records is the commit built, not the one configured.
set(HOPPERFLOW_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_custom_target(hopperflow_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${HOPPERFLOW_VERSION_CPP}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${HOPPERFLOW_VERSION_CPP}
  VERBATIM
  COMMENT "hopperflow version from git describe")
add_executable(hopperflow
  main.cpp
  common.cpp
  cmd_arc.cpp
  cmd_run.cpp
  cmd_sweep.cpp
  cmd_report.cpp
  cmd_study.cpp
  cmd_bench.cpp
  cmd_bench_fcrit.cpp
  cmd_bench_early_stop.cpp
  ${HOPPERFLOW_VERSION_CPP})
add_dependencies(hopperflow hopperflow_version)
target_include_directories(hopperflow PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopperflow PRIVATE hopperflow_options hopperflow_arc hopperflow_render hopperflow_io hopperflow_dem hopperflow_sweeps hopperflow_report hopperflow_lab SQLite::SQLite3 OpenMP::OpenMP_CXX
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
# The program is build/hopperflow.
set_target_properties(hopperflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
