# swarmgrid::runtime: the World, the clock, sensing, the auditor, the tick loop and its metrics, the
# recording and its offline judge, scenarios, and the embedding API (Swarm). It depends on nothing above
# agents/: the approaches plug in through runtime/pilot.hpp (approaches/).
add_library(swarmgrid_runtime
  src/scenario.cpp src/static_map.cpp src/paper_experiments.cpp src/scenario_file.cpp src/world.cpp src/tiles.cpp src/scale_workload.cpp src/auditor.cpp src/tick_loop.cpp src/metrics.cpp src/recording.cpp src/swarm.cpp src/deterministic_schedule.cpp src/validate.cpp src/movingai.cpp src/mapf_validate.cpp src/faults.cpp src/version.cpp)
add_library(swarmgrid::runtime ALIAS swarmgrid_runtime)
# swarmgrid/version.hpp, from the project's version.
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/include/swarmgrid/version.hpp @ONLY)
target_include_directories(swarmgrid_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated/include>)
target_link_libraries(swarmgrid_runtime
  PUBLIC swarmgrid::agents
  PRIVATE TBB::tbb nlohmann_json::nlohmann_json swarmgrid::warnings)
