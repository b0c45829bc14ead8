# swarmgrid::distributed: the runtime beyond one machine, over MPI (Open MPI from Debian), by domain
# decomposition into slabs of z (docs/distributed.md). Built where MPI is found (SWARMGRID_MPI).
# Depends on lockgrid and cep.
add_library(swarmgrid_distributed
  src/slab_decomposition.cpp
  src/rma_lock_table.cpp
  src/grant_exchange.cpp
  src/halo_exchange.cpp)
add_library(swarmgrid::distributed ALIAS swarmgrid_distributed)
target_include_directories(swarmgrid_distributed PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(swarmgrid_distributed PUBLIC swarmgrid::lockgrid swarmgrid::cep MPI::MPI_CXX PRIVATE swarmgrid::warnings)

# The tests run under mpirun on loopback, 1 to 4 ranks (label mpi): as root in CI, more ranks than cores.
# vader's single-copy transfers need ptrace rights a container may not grant: copied through shared memory instead.
set(SWARMGRID_MPIRUN ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe)
set(SWARMGRID_MPI_ENV OMPI_MCA_btl_vader_single_copy_mechanism=none)
# distributed_<name>_test from tests/<name>_test.cpp, run as mpi.<name>.<N>_ranks for N = 1 to 4 (seed 1).
function(swarmgrid_add_mpi_test name)
  add_executable(distributed_${name}_test tests/${name}_test.cpp)
  target_link_libraries(distributed_${name}_test PRIVATE swarmgrid::distributed swarmgrid::warnings)
  foreach(ranks 1 2 3 4)
    add_test(NAME mpi.${name}.${ranks}_ranks COMMAND ${SWARMGRID_MPIRUN} ${MPIEXEC_NUMPROC_FLAG} ${ranks} $<TARGET_FILE:distributed_${name}_test> 1)
    set_tests_properties(mpi.${name}.${ranks}_ranks PROPERTIES LABELS mpi TIMEOUT 120 ENVIRONMENT ${SWARMGRID_MPI_ENV})
  endforeach()
endfunction()
swarmgrid_add_mpi_test(lock_table)
swarmgrid_add_mpi_test(halo_exchange)
swarmgrid_add_mpi_test(migration)

# A rank killed while the others wait in an exchange: Open MPI ends the job, which exits non-zero (WILL_FAIL)
# within the 30 s a hung run would exceed (a timeout fails the test whatever WILL_FAIL says).
add_test(NAME mpi.lock_table.a_rank_dies COMMAND ${SWARMGRID_MPIRUN} ${MPIEXEC_NUMPROC_FLAG} 3 $<TARGET_FILE:distributed_lock_table_test> 1 --die 1 5)
set_tests_properties(mpi.lock_table.a_rank_dies PROPERTIES LABELS mpi TIMEOUT 30 WILL_FAIL TRUE ENVIRONMENT ${SWARMGRID_MPI_ENV})

add_executable(bench_lock_exchange bench/bench_lock_exchange.cpp)
target_link_libraries(bench_lock_exchange PRIVATE swarmgrid::distributed swarmgrid::warnings)
add_executable(bench_halo_exchange bench/bench_halo_exchange.cpp)
target_link_libraries(bench_halo_exchange PRIVATE swarmgrid::distributed swarmgrid::warnings)
