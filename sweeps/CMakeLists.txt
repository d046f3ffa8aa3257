# Sweep engine: sweep files, grid expansion, frequency bisection, OpenMP scheduler, SQLite
# record, Table 4 export.
add_library(hopperflow_sweeps STATIC
  bisection.cpp
  collapse.cpp
  collapse_study.cpp
  arch_study.cpp
  onset.cpp
  protocol.cpp
  binomial.cpp
  run_record.cpp
  statistical.cpp
  synthetic.cpp
  groundtruth.cpp
  summary.cpp
  sweep_spec.cpp
  store.cpp
  store_read.cpp
  shard.cpp
  merge.cpp
  cell_search.cpp
  early_stop_replay.cpp
  scheduler.cpp
  table.cpp
  table_render.cpp
  survival_plot.cpp)
target_include_directories(hopperflow_sweeps PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(hopperflow_sweeps
  PUBLIC hopperflow_dem hopperflow_io nlohmann_json::nlohmann_json
  PRIVATE hopperflow_options hopperflow_arc hopperflow_render SQLite::SQLite3 OpenMP::OpenMP_CXX)

# The HTML report (report.cpp): its page, style sheet and script (sweeps/report/) and the chart
# library are embedded at build time. Chart.js comes from Debian's libjs-chart.js (tools/setup).
find_file(HOPPERFLOW_CHART_JS chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH)
if(NOT HOPPERFLOW_CHART_JS)
  message(FATAL_ERROR "chart.min.js not found: install Debian's libjs-chart.js (tools/setup does), "
                      "or set -DHOPPERFLOW_CHART_JS=/path/to/chart.min.js (the UMD build of Chart.js 3.9)")
endif()
set(HF_REPORT_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)
set(HF_REPORT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/report/page.html ${CMAKE_CURRENT_SOURCE_DIR}/report/page.css
                      ${CMAKE_CURRENT_SOURCE_DIR}/report/page.js)
add_custom_command(OUTPUT ${HF_REPORT_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/report -DCHART_JS=${HOPPERFLOW_CHART_JS}
          -DOUTPUT=${HF_REPORT_ASSETS_CPP} -P ${CMAKE_CURRENT_SOURCE_DIR}/report/embed.cmake
  DEPENDS ${HF_REPORT_SOURCES} ${HOPPERFLOW_CHART_JS} ${CMAKE_CURRENT_SOURCE_DIR}/report/embed.cmake
  COMMENT "Embedding the report page and Chart.js")
add_library(hopperflow_report STATIC report.cpp ${HF_REPORT_ASSETS_CPP})
target_include_directories(hopperflow_report PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(hopperflow_report PUBLIC hopperflow_sweeps PRIVATE hopperflow_options)
# Chart.js is one literal of about 200 KB, past the 65536 characters ISO C++ guarantees (GCC and
# Clang have no such limit).
set_source_files_properties(${HF_REPORT_ASSETS_CPP} PROPERTIES COMPILE_OPTIONS "-Wno-overlength-strings")
