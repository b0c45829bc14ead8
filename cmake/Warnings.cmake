# Warning flags are private to the project: consumers of the libraries do not inherit them.
add_library(swarmgrid_warnings INTERFACE)
add_library(swarmgrid::warnings ALIAS swarmgrid_warnings)
target_compile_options(swarmgrid_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wnon-virtual-dtor -Wold-style-cast)
