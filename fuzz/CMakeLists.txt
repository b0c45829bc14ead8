# Coverage-guided fuzzing (docs/reliability.md): one libFuzzer target per reader of outside input, each
# with its seed corpus in fuzz/corpus/<name>/ and the inputs that once broke it in tests/fuzz/<name>/.
#   the `fuzz` preset (clang, SWARMGRID_SANITIZER=fuzzer): <name>_fuzz, linked with libFuzzer; CTest (label
#     fuzz) runs each for SWARMGRID_FUZZ_SECONDS and fails on a crash, a leak, a timeout or running out of
#     memory; scripts/fuzz.sh NAME SECONDS runs one by hand.
#   every other build: <name>_replay, the same target run once on each seed and regression input (label unit).
set(SWARMGRID_FUZZ_TARGETS scenario epl recording movingai)
set(SWARMGRID_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzz target runs under CTest (the fuzz preset)")
set(SWARMGRID_FUZZ_FLAGS -rss_limit_mb=2048 -timeout=10 -max_len=4096)
# ASan keeps freed memory rather than returning it to the system: on this machine its madvise calls stalled
# a target for over 10 s under load (a timeout that no input causes: each reran alone in under 0.5 s);
# the RSS limit bounds what is kept.
set(SWARMGRID_FUZZ_ASAN_OPTIONS detect_leaks=1:allocator_release_to_os_interval_ms=-1)

foreach(name IN LISTS SWARMGRID_FUZZ_TARGETS)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(regressions ${PROJECT_SOURCE_DIR}/tests/fuzz/${name})
  if(SWARMGRID_SANITIZER STREQUAL "fuzzer")
    add_executable(${name}_fuzz ${name}_fuzz.cpp)
    target_link_libraries(${name}_fuzz PRIVATE swarmgrid::runtime swarmgrid::warnings)
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
    # New inputs go to a scratch corpus in the build tree (the first directory); the tree's seeds and
    # regressions are read only.
    set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
    add_test(NAME fuzz.${name}
             COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=${SWARMGRID_FUZZ_ASAN_OPTIONS} UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
                     $<TARGET_FILE:${name}_fuzz> ${SWARMGRID_FUZZ_FLAGS} -max_total_time=${SWARMGRID_FUZZ_SECONDS}
                     -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}-
                     ${work} ${corpus} ${regressions})
    set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz RUN_SERIAL TRUE
                         FIXTURES_REQUIRED fuzz_dirs TIMEOUT 900)
  else()
    add_executable(${name}_replay ${name}_fuzz.cpp replay_main.cpp)
    target_link_libraries(${name}_replay PRIVATE swarmgrid::runtime swarmgrid::warnings)
    add_test(NAME unit.fuzz_replay.${name} COMMAND ${name}_replay ${corpus} ${regressions})
    set_tests_properties(unit.fuzz_replay.${name} PROPERTIES LABELS unit)
  endif()
endforeach()
if(SWARMGRID_SANITIZER STREQUAL "fuzzer")
  set(dirs)
  foreach(name IN LISTS SWARMGRID_FUZZ_TARGETS)
    list(APPEND dirs ${CMAKE_CURRENT_BINARY_DIR}/work/${name} ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  endforeach()
  add_test(NAME fuzz.make_dirs COMMAND ${CMAKE_COMMAND} -E make_directory ${dirs})
  set_tests_properties(fuzz.make_dirs PROPERTIES FIXTURES_SETUP fuzz_dirs LABELS fuzz)
endif()
