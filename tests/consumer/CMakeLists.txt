# A project outside the tree that uses the installed package (tests/consumer_test.sh configures it with
# CMAKE_PREFIX_PATH at the install prefix): what docs/embedding.md shows a user.
cmake_minimum_required(VERSION 3.25)
project(swarmgrid_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(swarmgrid 0.2 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE swarmgrid::runtime)
