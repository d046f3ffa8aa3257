find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(hopperflow_catch_main OBJECT catch_main.cpp)
target_link_libraries(hopperflow_catch_main PUBLIC Catch2::Catch2)
# In a Release build the test sources outside tests/dem are compiled at -O1, not -O3, which
# compiles them in a third less time (a clean build is most of CI's time): they drive the
# libraries and the command line, whose code runs at the build type's level. tests/dem keeps it:
# its sources instantiate the engine's templates, and the linker may take their copies for the
# libraries' runs as well, which would then run at -O1.
set(HOPPERFLOW_TEST_OPT $<$<CONFIG:Release>:-O1>)
target_compile_options(hopperflow_catch_main PRIVATE ${HOPPERFLOW_TEST_OPT})

# The statistical coverage studies, some of the longest cases, first: ctest starts the cases in
# this order on a clean build, so they do not end the run alone. The thread tests stay last: their
# runs on 2 and 3 threads slow down most when other tests share the cores.
add_executable(hopperflow_tests
  sweeps/test_statistical.cpp
  sweeps/test_protocol.cpp
  sweeps/test_survival.cpp
  sweeps/test_old_estimator.cpp
  arc/test_stress_arc.cpp
  arc/test_table1.cpp
  arc/test_dem_mapping.cpp
  cli/test_cli_arc.cpp
  cli/test_cli_run.cpp
  cli/test_cli_sweep.cpp
  cli/test_cli_shard.cpp
  cli/test_cli_statistical.cpp
  cli/test_cli_probability.cpp
  cli/test_cli_golden.cpp
  cli/test_cli_report.cpp
  cli/test_cli_bench.cpp
  sweeps/test_bisection.cpp
  sweeps/test_collapse.cpp
  sweeps/test_sweep_spec.cpp
  sweeps/test_store.cpp
  sweeps/test_shard.cpp
  io/test_scene_defaults.cpp
  render/test_line_plot.cpp
  dem/test_contact_law.cpp
  dem/test_neighbours.cpp
  dem/test_walls.cpp
  dem/test_dynamics.cpp
  dem/test_hopper.cpp
  dem/test_stress_state.cpp
  dem/test_arch.cpp
  dem/test_stress.cpp
  dem/test_pair_lanes.cpp
  dem/test_threads.cpp
  dem/test_early_stop.cpp)
target_link_libraries(hopperflow_tests PRIVATE hopperflow_options hopperflow_catch_main
                      hopperflow_arc hopperflow_dem hopperflow_io hopperflow_sweeps SQLite::SQLite3 nlohmann_json::nlohmann_json)
target_include_directories(hopperflow_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
get_target_property(hopperflow_light_tests hopperflow_tests SOURCES)
list(FILTER hopperflow_light_tests EXCLUDE REGEX "^dem/")
set_source_files_properties(${hopperflow_light_tests} PROPERTIES
                            COMPILE_OPTIONS "${HOPPERFLOW_TEST_OPT}")
target_compile_definitions(hopperflow_tests PRIVATE
  HOPPERFLOW_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  HOPPERFLOW_BINARY="$<TARGET_FILE:hopperflow>"
  HOPPERFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(hopperflow_tests hopperflow)
# The sanitizer build ignores fontconfig's caches, which it keeps until exit by design.
# -w NoTests: an entry whose name matches no test (e.g. a name with ';', which ctest splits)
# fails instead of passing without running anything.
catch_discover_tests(hopperflow_tests TEST_SPEC "~[lanes]" EXTRA_ARGS -w NoTests PROPERTIES
                     ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tools/lsan.supp")
# The cases that need AVX-512 (tag [lanes]): on a processor without it they end with exit 77
# (tests/skip.hpp) and ctest reports them skipped, not passed.
catch_discover_tests(hopperflow_tests TEST_SPEC "[lanes]" EXTRA_ARGS -w NoTests PROPERTIES
                     ENVIRONMENT "HOPPERFLOW_SKIP_EXIT=77" SKIP_RETURN_CODE 77)

# tools/slurm/submit without a cluster, then against a real one-node Slurm on this machine
# (installed from Debian if missing; skipped, exit 77, with the reason printed when it cannot be).
add_test(NAME slurm.submit_dry_run COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/submit_dry_run.sh)
add_test(NAME slurm.local_cluster COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/local_cluster.sh)
set_tests_properties(slurm.submit_dry_run slurm.local_cluster PROPERTIES
  ENVIRONMENT "HOPPERFLOW_BINARY=$<TARGET_FILE:hopperflow>")
set_tests_properties(slurm.local_cluster PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1800 RUN_SERIAL TRUE)

# The report page in headless Chromium (tests/report/browser_test.py; Debian's python3, where
# python3-websocket installs). Skipped, exit 77, with the reason printed when the browser or the
# module is missing; ./tools/test installs both.
find_program(HOPPERFLOW_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(HOPPERFLOW_DEBIAN_PYTHON)
  add_test(NAME report.browser
           COMMAND ${HOPPERFLOW_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report/browser_test.py
                   $<TARGET_FILE:hopperflow> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/report-test)
  set_tests_properties(report.browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# The layout of every C++ file is .clang-format's (tests/style/clang_format.sh; skipped, exit 77,
# with the reason printed when clang-format is missing; ./tools/test installs it).
add_test(NAME style.clang_format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/style/clang_format.sh)
set_tests_properties(style.clang_format PROPERTIES SKIP_RETURN_CODE 77)
# The whole tree passes .clang-tidy (tests/style/clang_tidy.sh; skipped, exit 77, when clang-tidy
# is missing). Two clang-tidy processes for 8-25 minutes (20-40 s a source): labelled `lint`, which
# ./tools/test leaves out unless HOPPERFLOW_LINT=1 (ctest -L lint runs it alone).
add_test(NAME style.clang_tidy COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/style/clang_tidy.sh
                                       ${CMAKE_BINARY_DIR})
set_tests_properties(style.clang_tidy PROPERTIES SKIP_RETURN_CODE 77 COST 20000 LABELS lint)
# No function over 80 lines unless it says why: .clang-tidy's size rule without a compiler, so
# that it holds on every run (tests/style/function_size.sh).
add_test(NAME style.function_size COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/style/function_size.sh)
# No source over 500 lines (tests/style/file_size.sh).
add_test(NAME style.file_size COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/style/file_size.sh)

# The stress suite of the benchmarks (hopperflow bench stress --quick: its two large cases left out;
# under a minute on one core): every hard scene must end ok, or unstable or escaped with a
# diagnostic, with finite numbers (exit 1 otherwise).
add_test(NAME bench.stress COMMAND $<TARGET_FILE:hopperflow> bench stress --quick
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
# Started first (COST), so that it runs beside the rest instead of after it.
set_tests_properties(bench.stress PROPERTIES TIMEOUT 900 COST 10000)
# bench scaling on two small sizes and two thread counts: exit 1 if a window's final state
# depends on the thread count (20-55 s).
add_test(NAME bench.scaling COMMAND $<TARGET_FILE:hopperflow> bench scaling --sizes 300 600
         --threads 1 2 --steps 200 --repeat 1 WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(bench.scaling PROPERTIES TIMEOUT 300 COST 5000)
