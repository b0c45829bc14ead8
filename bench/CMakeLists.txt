# Google Benchmark executables (not tests: timings live here and in docs/, never in assertions).
add_executable(bench_lockgrid bench_lockgrid.cpp)
target_link_libraries(bench_lockgrid PRIVATE swarmgrid::lockgrid benchmark::benchmark swarmgrid::warnings)

add_executable(bench_cep bench_cep.cpp)
target_link_libraries(bench_cep PRIVATE swarmgrid::cep benchmark::benchmark swarmgrid::warnings)

add_executable(bench_runtime bench_runtime.cpp)
target_link_libraries(bench_runtime PRIVATE swarmgrid::runtime benchmark::benchmark swarmgrid::warnings)
