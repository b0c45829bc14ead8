# Every dependency comes from a Debian package (scripts/install-deps.sh installs them).
find_package(Threads REQUIRED)
find_package(TBB REQUIRED COMPONENTS tbb)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

# Debian ships moodycamel ConcurrentQueue without a CMake config: find its header and wrap it in a target.
find_path(CONCURRENTQUEUE_INCLUDE_DIR concurrentqueue/concurrentqueue.h REQUIRED)
add_library(concurrentqueue INTERFACE)
add_library(moodycamel::concurrentqueue ALIAS concurrentqueue)
target_include_directories(concurrentqueue SYSTEM INTERFACE ${CONCURRENTQUEUE_INCLUDE_DIR})

# SIMDe (libsimde-dev, header-only, no CMake config): the AVX-512 intrinsics of the test build that runs the
# CEP stage's avx512 kernels on CPUs without AVX-512 (cep/src/avx512_emulation.hpp). Nothing users link uses it.
find_path(SIMDE_INCLUDE_DIR simde/x86/avx512.h REQUIRED)
add_library(simde INTERFACE)
add_library(simde::simde ALIAS simde)
target_include_directories(simde SYSTEM INTERFACE ${SIMDE_INCLUDE_DIR})

# OMPL (libompl-dev) has a CMake config with variables only, and its OMPL_LIBRARIES names Boost libraries
# Debian does not install unversioned: wrap the headers and libompl.so itself (which pulls Boost in) in a
# target (NOTES-toolchain.md).
find_package(ompl REQUIRED)
find_library(OMPL_SHARED_LIBRARY NAMES ompl HINTS ${OMPL_LIBRARY_DIRS} REQUIRED)
add_library(ompl_shared INTERFACE)
add_library(ompl::ompl ALIAS ompl_shared)
target_include_directories(ompl_shared SYSTEM INTERFACE ${OMPL_INCLUDE_DIR})
target_link_libraries(ompl_shared INTERFACE ${OMPL_SHARED_LIBRARY})
