# Contention suites on plain std::threads (label: stress), run in every build and under TSan and ASan+UBSan.
swarmgrid_add_gtest(lockgrid_stress LABEL stress SERIAL
  SOURCES lockgrid_stress.cpp
  LIBS swarmgrid::lockgrid swarmgrid::testsupport Threads::Threads)

# Canaries: in a sanitizer build, a deliberate bug must be reported, or the sanitizer run proves nothing.
if(NOT SWARMGRID_SANITIZER STREQUAL "none")
  add_executable(sanitizer_canary sanitizer_canary.cpp)
  target_link_libraries(sanitizer_canary PRIVATE Threads::Threads moodycamel::concurrentqueue TBB::tbb)
  if(SWARMGRID_SANITIZER STREQUAL "thread")
    set(canaries "race|WARNING: ThreadSanitizer: data race" "queue_race|WARNING: ThreadSanitizer: data race"
                 "tbb_task_race|WARNING: ThreadSanitizer: data race")
  else()
    set(canaries "overflow|ERROR: AddressSanitizer: heap-buffer-overflow"
                 "shift|runtime error: shift exponent")
  endif()
  foreach(canary IN LISTS canaries)
    string(REPLACE "|" ";" parts "${canary}")
    list(GET parts 0 what)
    list(GET parts 1 expected)
    add_test(NAME stress.sanitizer_canary.${what} COMMAND ${SWARMGRID_TEST_LAUNCHER} $<TARGET_FILE:sanitizer_canary> ${what})
    set_tests_properties(stress.sanitizer_canary.${what} PROPERTIES LABELS stress PASS_REGULAR_EXPRESSION "${expected}"
                         SKIP_REGULAR_EXPRESSION "canary skipped")
  endforeach()
endif()

swarmgrid_add_gtest(cep_stress LABEL stress SERIAL
  SOURCES cep_stress.cpp
  LIBS swarmgrid::cep swarmgrid::testsupport Threads::Threads)

swarmgrid_add_gtest(swarm_stress LABEL stress SERIAL
  SOURCES swarm_stress.cpp
  LIBS swarmgrid::approaches swarmgrid::testsupport)
