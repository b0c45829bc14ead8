# swarmgrid::cep: the complex event processing stage (MPSC ingest, time windows, EPL queries compiled to
# spatial joins, prediction sinks). Knows no agent and no World.
foreach(listing 1 2 3)
  set(epl ${CMAKE_CURRENT_SOURCE_DIR}/queries/paper_listing${listing}.epl)
  file(READ ${epl} PAPER_QUERY_${listing})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${epl})
endforeach()
configure_file(src/paper_queries.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/paper_queries.hpp @ONLY)

# The stage's sources (src/stage.cpp's top comment maps each of its concepts to its file under src/stage/).
set(SWARMGRID_CEP_STAGE_SOURCES
  src/stage.cpp
  src/stage/admission.cpp
  src/stage/general_probes.cpp
  src/stage/processing_order.cpp
  src/stage/query_plan.cpp
  src/stage/scan_dispatch.cpp
  src/stage/tasks.cpp)
set(SWARMGRID_CEP_SOURCES
  src/epl.cpp
  src/epl_evaluate.cpp
  src/event_queue.cpp
  src/events.cpp
  src/known_obstacles.cpp
  src/prediction.cpp
  src/reference.cpp
  src/shards.cpp
  ${SWARMGRID_CEP_STAGE_SOURCES})
add_library(swarmgrid_cep ${SWARMGRID_CEP_SOURCES})
add_library(swarmgrid::cep ALIAS swarmgrid_cep)
target_include_directories(swarmgrid_cep
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(swarmgrid_cep PUBLIC moodycamel::concurrentqueue Threads::Threads PRIVATE swarmgrid::warnings)

# The stage compiled without its x86 vector kernels (the portable kernel alone, as on another CPU): an
# object library nothing links, so that every build checks that this configuration still compiles.
add_library(swarmgrid_cep_no_simd_check OBJECT ${SWARMGRID_CEP_STAGE_SOURCES})
target_compile_definitions(swarmgrid_cep_no_simd_check PRIVATE SWARMGRID_CEP_NO_SIMD)
target_include_directories(swarmgrid_cep_no_simd_check
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(swarmgrid_cep_no_simd_check PRIVATE moodycamel::concurrentqueue swarmgrid::warnings)

# The stage with its avx512 kernels on emulated intrinsics (src/avx512_emulation.hpp: SIMDe and a few written
# from Intel's pseudo-code), compiled for AVX2: the library cep_avx512_emulated_test links, so that the
# differential and golden suites check the avx512 kernels on the AVX2 machines CI runs on. Users never link it.
add_library(swarmgrid_cep_avx512_emulated STATIC ${SWARMGRID_CEP_SOURCES})
add_library(swarmgrid::cep_avx512_emulated ALIAS swarmgrid_cep_avx512_emulated)
target_compile_definitions(swarmgrid_cep_avx512_emulated PRIVATE SWARMGRID_CEP_EMULATE_AVX512)
target_compile_options(swarmgrid_cep_avx512_emulated PRIVATE -mavx2 -mbmi -mbmi2 -mpopcnt)
target_include_directories(swarmgrid_cep_avx512_emulated
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(swarmgrid_cep_avx512_emulated
  PUBLIC moodycamel::concurrentqueue Threads::Threads PRIVATE simde::simde swarmgrid::warnings)
