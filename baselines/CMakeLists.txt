# swarmgrid::baselines: the planners the paper's system is measured against: PIBT, and the
# offline planners PSO, greedy+GA, RRT and RRT* (through OMPL) with their grid map and voxel traversal.
add_library(swarmgrid_baselines src/pibt.cpp src/grid_map.cpp src/greedy_ga.cpp src/pso.cpp src/sampling.cpp)
add_library(swarmgrid::baselines ALIAS swarmgrid_baselines)
target_include_directories(swarmgrid_baselines PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(swarmgrid_baselines
  PUBLIC swarmgrid::lockgrid Eigen3::Eigen
  PRIVATE ompl::ompl swarmgrid::warnings)
