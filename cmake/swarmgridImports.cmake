# Imported targets for the dependencies Debian ships without a usable CMake config. Used by the build
# (cmake/Dependencies.cmake) and installed beside swarmgridConfig.cmake, so that a consumer's targets name
# the same ones. Each is made once, and only when asked:
#   moodycamel::concurrentqueue  always (swarmgrid::cep's public headers include it)
#   simde::simde                 SWARMGRID_IMPORT_SIMDE: the build's AVX-512 emulation test target only
#   ompl::ompl                   SWARMGRID_IMPORT_OMPL: swarmgrid::baselines links it
# OMPL's config has variables only, and its OMPL_LIBRARIES names Boost libraries Debian does not install
# unversioned: the target wraps its headers and libompl.so itself, which pulls Boost in.
if(NOT TARGET moodycamel::concurrentqueue)
  find_path(CONCURRENTQUEUE_INCLUDE_DIR concurrentqueue/concurrentqueue.h REQUIRED)
  add_library(moodycamel::concurrentqueue INTERFACE IMPORTED GLOBAL)
  target_include_directories(moodycamel::concurrentqueue SYSTEM INTERFACE ${CONCURRENTQUEUE_INCLUDE_DIR})
endif()
if(SWARMGRID_IMPORT_SIMDE AND NOT TARGET simde::simde)
  find_path(SIMDE_INCLUDE_DIR simde/x86/avx512.h REQUIRED)
  add_library(simde::simde INTERFACE IMPORTED GLOBAL)
  target_include_directories(simde::simde SYSTEM INTERFACE ${SIMDE_INCLUDE_DIR})
endif()
if(SWARMGRID_IMPORT_OMPL AND NOT TARGET ompl::ompl)
  find_package(ompl REQUIRED)
  find_library(OMPL_SHARED_LIBRARY NAMES ompl HINTS ${OMPL_LIBRARY_DIRS} REQUIRED)
  add_library(ompl::ompl INTERFACE IMPORTED GLOBAL)
  target_include_directories(ompl::ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIR})
  target_link_libraries(ompl::ompl INTERFACE ${OMPL_SHARED_LIBRARY})
endif()
