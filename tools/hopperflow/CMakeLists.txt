configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.hpp @ONLY)
add_executable(hopperflow
  main.cpp
  common.cpp
  cmd_arc.cpp
  cmd_run.cpp
  cmd_sweep.cpp
  cmd_bench.cpp
  cmd_bench_fcrit.cpp)
target_include_directories(hopperflow PRIVATE ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopperflow PRIVATE hopperflow_options hopperflow_arc hopperflow_render hopperflow_io hopperflow_dem hopperflow_sweeps SQLite::SQLite3 OpenMP::OpenMP_CXX
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
# The program is build/hopperflow.
set_target_properties(hopperflow PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
