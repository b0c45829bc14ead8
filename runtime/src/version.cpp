// The library's version (swarmgrid/version.hpp).
#include "swarmgrid/version.hpp"

namespace swarmgrid {

const char* version() noexcept { return SWARMGRID_VERSION_STRING; }

}  // namespace swarmgrid
