# swarmgrid::runtime: the World, the clock, sensing, the auditor, the simulation loop and its metrics.
add_library(swarmgrid_runtime src/scenario.cpp src/world.cpp src/auditor.cpp src/simulation.cpp src/swarm.cpp src/validate.cpp)
add_library(swarmgrid::runtime ALIAS swarmgrid_runtime)
target_include_directories(swarmgrid_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(swarmgrid_runtime
  PUBLIC swarmgrid::agents swarmgrid::baselines
  PRIVATE TBB::tbb nlohmann_json::nlohmann_json swarmgrid::warnings)
