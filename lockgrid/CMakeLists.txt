# swarmgrid::lockgrid: the location lock table. Depends on nothing else in the project.
add_library(swarmgrid_lockgrid
  src/grid_shape.cpp
  src/striped_mutex_lock_grid.cpp)
add_library(swarmgrid::lockgrid ALIAS swarmgrid_lockgrid)
target_include_directories(swarmgrid_lockgrid PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(swarmgrid_lockgrid PRIVATE swarmgrid::warnings)
