# Programs that use swarmgrid as a library, built and run as tests (label: unit).
add_executable(embed_example embed_example.cpp)
target_link_libraries(embed_example PRIVATE swarmgrid::runtime swarmgrid::warnings)
add_test(NAME unit.embed_example COMMAND ${SWARMGRID_TEST_LAUNCHER} $<TARGET_FILE:embed_example>)
set_tests_properties(unit.embed_example PROPERTIES LABELS unit)
