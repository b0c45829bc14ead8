# The `swarmgrid` command line (CLI11): experiment, run, validate, approaches, scale.
find_package(Git QUIET)
set(SWARMGRID_GIT_DESCRIBE "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE SWARMGRID_GIT_DESCRIBE
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
add_executable(swarmgrid swarmgrid.cpp scale_command.cpp scale_case.cpp mapf_options.cpp fault_option.cpp)
target_compile_definitions(swarmgrid PRIVATE SWARMGRID_GIT_DESCRIBE="${SWARMGRID_GIT_DESCRIBE}")
target_link_libraries(swarmgrid PRIVATE swarmgrid::approaches CLI11::CLI11 nlohmann_json::nlohmann_json swarmgrid::warnings)
