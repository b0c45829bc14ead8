# swarmgrid::baselines: the approaches the paper's system is measured against (issue 5). So far PIBT.
add_library(swarmgrid_baselines src/pibt.cpp)
add_library(swarmgrid::baselines ALIAS swarmgrid_baselines)
target_include_directories(swarmgrid_baselines PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(swarmgrid_baselines PUBLIC swarmgrid::lockgrid PRIVATE swarmgrid::warnings)
