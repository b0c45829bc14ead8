# swarmgrid: a lock-free concurrent runtime that generates collision-free paths for swarms of UAVs online.
# This file is the table of contents of the system; each folder is one part (see docs/design.md).
cmake_minimum_required(VERSION 3.25)
project(swarmgrid VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Sanitizers)     # SWARMGRID_SANITIZER = none | thread | address-undefined
include(Warnings)       # swarmgrid::warnings, linked PRIVATE by every target
include(Dependencies)   # oneTBB, Eigen3, concurrentqueue, GoogleTest, Google Benchmark (Debian packages)

enable_testing()
include(SwarmgridTesting)  # swarmgrid_add_gtest(): labels, sanitizer launcher, workload knob

# The parts, in dependency order (each depends only on those above it; runtime does not use baselines).
# The fuzz build (SWARMGRID_SANITIZER=fuzzer) builds only the readers of outside input and their targets.
add_subdirectory(lockgrid)   # the location lock table: one atomic word per cell, CAS acquire / release
add_subdirectory(cep)        # complex event processing: MPSC ingest, windows, EPL queries, prediction sinks
add_subdirectory(agents)     # UAV actors: stochastic greedy step, redirect, hover, backtrack (uses cep, lockgrid)
if(NOT SWARMGRID_SANITIZER STREQUAL "fuzzer")
  add_subdirectory(baselines)  # the planners measured against the paper's: PSO, greedy+GA, RRT, RRT* (OMPL), PIBT (uses lockgrid)
endif()
add_subdirectory(runtime)    # the World, sensing, the auditor, the tick loop and metrics, Swarm (uses agents)
# Beyond one machine: the lock table and the zone's slabs over MPI. AUTO builds it where MPI is found, in
# builds without a sanitizer (Open MPI's libraries are not instrumented).
set(SWARMGRID_MPI AUTO CACHE STRING "build distributed/ over MPI: AUTO (where found), ON or OFF")
if(SWARMGRID_MPI STREQUAL "ON" OR (SWARMGRID_MPI STREQUAL "AUTO" AND SWARMGRID_SANITIZER STREQUAL "none"))
  if(SWARMGRID_MPI STREQUAL "ON")
    find_package(MPI REQUIRED COMPONENTS CXX)
  else()
    find_package(MPI QUIET COMPONENTS CXX)
  endif()
  if(MPI_CXX_FOUND)
    add_subdirectory(distributed)  # slabs of z over MPI ranks, the lock table by RMA atomics or by request/grant (uses lockgrid)
  else()
    message(STATUS "swarmgrid: MPI not found, distributed/ not built (apt-get install libopenmpi-dev openmpi-bin)")
  endif()
endif()
add_subdirectory(fuzz)       # libFuzzer targets (fuzz preset, label fuzz), replayed elsewhere (label unit)
if(SWARMGRID_SANITIZER STREQUAL "fuzzer")
  return()
endif()
add_subdirectory(approaches) # every approach behind the runtime's Pilot interface, and their registry (uses runtime, baselines)
add_subdirectory(app)        # the `swarmgrid` command line
add_subdirectory(examples)   # programs that embed the runtime, run as tests (docs/embedding.md)

# Proof and speed.
add_subdirectory(tests)      # GoogleTest unit tests                               (label: unit)
add_subdirectory(stress)     # std::thread contention suites, run under TSan/ASan   (label: stress)
add_subdirectory(models)     # spin (Promela) and Relacy models of the protocol     (label: model)
add_subdirectory(bench)      # Google Benchmark executables                          (not tests)

# The installed package: libraries, headers, the binary, swarmgridConfig.cmake, cpack -G DEB.
include(Install)
