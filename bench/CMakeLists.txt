# Google Benchmark executables (not tests: timings live here and in docs/, never in assertions).
add_executable(bench_lockgrid bench_lockgrid.cpp)
target_link_libraries(bench_lockgrid PRIVATE swarmgrid::lockgrid benchmark::benchmark swarmgrid::warnings)

add_executable(bench_cep bench_cep.cpp)
target_link_libraries(bench_cep PRIVATE swarmgrid::cep benchmark::benchmark swarmgrid::warnings)

add_executable(bench_agents bench_agents.cpp)
target_link_libraries(bench_agents PRIVATE swarmgrid::agents benchmark::benchmark swarmgrid::warnings)

add_executable(bench_runtime bench_runtime.cpp)
target_link_libraries(bench_runtime PRIVATE swarmgrid::approaches benchmark::benchmark swarmgrid::warnings)

# A fixed number of bench_cep's ticks through the stage, for instruction counts under callgrind (docs/cep-speed.md).
add_executable(cep_ticks cep_ticks.cpp)
target_link_libraries(cep_ticks PRIVATE swarmgrid::cep CLI11::CLI11 swarmgrid::warnings)
