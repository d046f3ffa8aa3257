# Sweep engine: sweep files, grid expansion, frequency bisection, OpenMP scheduler, SQLite
# record, Table 4 export.
add_library(hopperflow_sweeps STATIC
  bisection.cpp
  statistical.cpp
  synthetic.cpp
  sweep_spec.cpp
  store.cpp
  shard.cpp
  merge.cpp
  scheduler.cpp
  table.cpp)
target_include_directories(hopperflow_sweeps PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(hopperflow_sweeps
  PUBLIC hopperflow_dem hopperflow_io nlohmann_json::nlohmann_json
  PRIVATE hopperflow_options hopperflow_arc hopperflow_render SQLite::SQLite3 OpenMP::OpenMP_CXX)
