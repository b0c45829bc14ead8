# swarmgrid::agents: the UAV actors' navigation (the paper's `proposed` approach and its guided variant:
# the known-obstacle map, distance fields, give-way mailboxes). Uses cep and lockgrid; never the World.
add_library(swarmgrid_agents src/navigator.cpp src/guided_step.cpp src/distance_field.cpp src/route_fields.cpp)
add_library(swarmgrid::agents ALIAS swarmgrid_agents)
target_include_directories(swarmgrid_agents PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(swarmgrid_agents PUBLIC swarmgrid::cep swarmgrid::lockgrid PRIVATE swarmgrid::warnings)
