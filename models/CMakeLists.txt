# Models of the lock protocol (label: model). Built and run in the plain (unsanitized) build only: Relacy
# runs its threads as fibers, which the sanitizers do not follow, and spin is a separate tool.

if(NOT SWARMGRID_SANITIZER STREQUAL "none")
  return()
endif()

# Relacy: the real BasicLockGrid code under the C++ memory model; weakened orderings must be caught.
find_path(RELACY_INCLUDE_DIR relacy/relacy.hpp REQUIRED)
add_executable(lockgrid_relacy relacy/lockgrid_relacy.cpp)
target_include_directories(lockgrid_relacy SYSTEM PRIVATE ${RELACY_INCLUDE_DIR})
# Relacy replaces the global operator new and the unsized delete only: sized deallocation (C++14) would
# hand its blocks to the C library free(). -Wno-subobject-linkage: the model instantiates the table with a
# type of its own anonymous namespace, on purpose.
target_compile_options(lockgrid_relacy PRIVATE -fno-sized-deallocation -Wno-subobject-linkage)
target_link_libraries(lockgrid_relacy PRIVATE swarmgrid::lockgrid)
add_test(NAME model.relacy.lockgrid_orderings COMMAND lockgrid_relacy 100000)
set_tests_properties(model.relacy.lockgrid_orderings PROPERTIES LABELS model TIMEOUT 600)

# spin: the protocol's logic, checked exhaustively on small grids (safety), plus its deadlock and
# livelock verdicts; check.sh fails on any verdict other than the expected one.
find_program(SPIN spin REQUIRED)
add_test(NAME model.spin.lock_protocol
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/spin/check.sh ${CMAKE_CURRENT_BINARY_DIR}/spin-work)
set_tests_properties(model.spin.lock_protocol PROPERTIES LABELS model TIMEOUT 900)
