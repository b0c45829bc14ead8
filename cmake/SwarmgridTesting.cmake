# Test helpers. Every test carries one of the labels unit, stress, model or fuzz.
include(GoogleTest)

# TSan binaries can die at start with "unexpected memory mapping" on kernels with high mmap randomness;
# running them with address randomisation off fixes that without touching system settings
# (docs/toolchain.md).
set(SWARMGRID_TEST_LAUNCHER "")
if(SWARMGRID_SANITIZER STREQUAL "thread")
  find_program(SETARCH setarch REQUIRED)
  set(SWARMGRID_TEST_LAUNCHER ${SETARCH} ${CMAKE_HOST_SYSTEM_PROCESSOR} -R)
endif()

# swarmgrid_add_gtest(<target> LABEL <unit|stress|model|fuzz> SOURCES ... LIBS ... [SERIAL])
function(swarmgrid_add_gtest target)
  cmake_parse_arguments(arg "SERIAL" "LABEL" "SOURCES;LIBS" ${ARGN})
  if(NOT arg_LABEL MATCHES "^(unit|stress|model|fuzz)$")
    message(FATAL_ERROR "${target}: LABEL must be unit, stress, model or fuzz")
  endif()
  add_executable(${target} ${arg_SOURCES})
  target_link_libraries(${target} PRIVATE ${arg_LIBS} GTest::gtest GTest::gtest_main swarmgrid::warnings)
  if(SWARMGRID_TEST_LAUNCHER)
    set_target_properties(${target} PROPERTIES CROSSCOMPILING_EMULATOR "${SWARMGRID_TEST_LAUNCHER}")
  endif()
  set(props LABELS ${arg_LABEL}
            ENVIRONMENT "SWARMGRID_STRESS_SCALE_DEFAULT=${SWARMGRID_DEFAULT_STRESS_SCALE}")
  if(arg_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()
