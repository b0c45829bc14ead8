# Warning flags are private to the project: consumers of the libraries do not inherit them.
add_library(swarmgrid_warnings INTERFACE)
add_library(swarmgrid::warnings ALIAS swarmgrid_warnings)
target_compile_options(swarmgrid_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wnon-virtual-dtor -Wold-style-cast
  # GCC 12 reports a false -Wrestrict inside libstdc++ for `"literal" + std::string` (GCC bug 105651).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
