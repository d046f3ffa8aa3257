# Stress-arc continuum model: pure functions, no dependency on the DEM.
add_library(hopperflow_arc STATIC
  arc/stress_arc.cpp
  arc/table1.cpp
  arc/dem_mapping.cpp)
target_include_directories(hopperflow_arc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopperflow_arc PRIVATE hopperflow_options)

# DEM of cohesive spheres in a vibrated wedge hopper (2D and 3D from one templated code path).
add_library(hopperflow_dem STATIC
  dem/scene.cpp
  dem/hopper.cpp
  dem/pair_lanes_choice.cpp)
# The lanes are AVX-512 code, run only where the processor has it (pair_lanes.hpp); no fused
# multiply-add, so that each lane's arithmetic is the scalar kernel's to the bit. Elsewhere than
# on x86-64 the scalar kernel alone is built.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(hopperflow_dem PRIVATE dem/pair_lanes.cpp)
  target_compile_definitions(hopperflow_dem PRIVATE HOPPERFLOW_PAIR_LANES=1)
  set_source_files_properties(dem/pair_lanes.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512vl;-ffp-contract=off")
endif()
target_include_directories(hopperflow_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopperflow_dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE hopperflow_options)

# Pictures: line plots (and later particle snapshots) drawn with cairo.
add_library(hopperflow_render STATIC
  render/line_plot.cpp
  render/snapshot.cpp
  render/heatmap.cpp)
target_include_directories(hopperflow_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopperflow_render PRIVATE hopperflow_options PkgConfig::CAIRO)

# JSON input at the edge: files, schemas (embedded at build time) and their validation.
set(HF_SCHEMAS_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_schemas.cpp)
file(GLOB HF_SCHEMA_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/schemas/*.json)
add_custom_command(OUTPUT ${HF_SCHEMAS_CPP}
  COMMAND ${CMAKE_COMMAND} -DSCHEMA_DIR=${CMAKE_SOURCE_DIR}/schemas -DOUTPUT=${HF_SCHEMAS_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/io/embed_schemas.cmake
  DEPENDS ${HF_SCHEMA_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/io/embed_schemas.cmake
  COMMENT "Embedding schemas/*.json")
add_library(hopperflow_io STATIC io/schemas.cpp io/scene_json.cpp io/vtk.cpp io/result_json.cpp ${HF_SCHEMAS_CPP})
target_include_directories(hopperflow_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hopperflow_io PUBLIC nlohmann_json::nlohmann_json hopperflow_dem PRIVATE hopperflow_options valijson)
# GCC 12 reports a false -Wrestrict inside libstdc++ string code that valijson's json_pointer
# instantiates (GCC bug 105329); it is not our code's warning.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(io/schemas.cpp PROPERTIES COMPILE_OPTIONS "-Wno-restrict")
endif()
