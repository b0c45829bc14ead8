# Every dependency comes from a Debian package (scripts/install-deps.sh installs them).
find_package(Threads REQUIRED)
find_package(TBB REQUIRED COMPONENTS tbb)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

# moodycamel ConcurrentQueue, SIMDe and OMPL's library: imported targets made by cmake/swarmgridImports.cmake,
# the file the installed package uses too (Debian ships no usable CMake config for them).
if(NOT SWARMGRID_SANITIZER STREQUAL "fuzzer")
  set(SWARMGRID_IMPORT_OMPL ON)
endif()
set(SWARMGRID_IMPORT_SIMDE ON)
include(swarmgridImports)
