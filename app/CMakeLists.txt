# The `swarmgrid` command line (CLI11): experiment, run, validate, approaches, scale.
find_package(Git QUIET)
set(SWARMGRID_GIT_DESCRIBE "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE SWARMGRID_GIT_DESCRIBE
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
# The replay page of `swarmgrid view`, compiled in.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/viewer/page.html SWARMGRID_VIEWER_PAGE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/page.html)
configure_file(viewer/page.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/viewer_page.hpp @ONLY)
add_executable(swarmgrid swarmgrid.cpp scale_command.cpp scale_case.cpp mapf_options.cpp fault_option.cpp view_command.cpp view_recording.cpp view_mapf.cpp)
target_include_directories(swarmgrid PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(swarmgrid PRIVATE SWARMGRID_GIT_DESCRIBE="${SWARMGRID_GIT_DESCRIBE}")
target_link_libraries(swarmgrid PRIVATE swarmgrid::approaches CLI11::CLI11 nlohmann_json::nlohmann_json swarmgrid::warnings)
