# swarmgrid::approaches: every approach behind the runtime's one interface (runtime/pilot.hpp), and the
# registry that lists them (the command line, the tests and the docs read the names from it): the paper's
# `proposed`, the offline planners (PSO, greedy+GA, RRT, RRT*) and PIBT.
add_library(swarmgrid_approaches src/registry.cpp src/proposed.cpp src/pso.cpp src/ga.cpp src/sampling.cpp src/pibt.cpp)
add_library(swarmgrid::approaches ALIAS swarmgrid_approaches)
target_include_directories(swarmgrid_approaches PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(swarmgrid_approaches
  PUBLIC swarmgrid::runtime
  PRIVATE swarmgrid::baselines swarmgrid::warnings)
