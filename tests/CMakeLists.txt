# Unit tests (label: unit). tests/support holds the helpers every test and stress suite shares.
add_library(swarmgrid_testsupport INTERFACE)
add_library(swarmgrid::testsupport ALIAS swarmgrid_testsupport)
target_include_directories(swarmgrid_testsupport INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)

swarmgrid_add_gtest(lockgrid_test LABEL unit
  SOURCES lockgrid_test.cpp
  LIBS swarmgrid::lockgrid swarmgrid::testsupport)

swarmgrid_add_gtest(cep_test LABEL unit
  SOURCES cep_epl_test.cpp cep_ingest_test.cpp cep_stage_test.cpp cep_differential_test.cpp cep_prediction_test.cpp cep_sharded_test.cpp
          cep_event_ring_test.cpp
  LIBS swarmgrid::cep swarmgrid::testsupport)
# cep_event_ring_test reads the stage's internal ring (cep/src/stage/event_ring.hpp).
target_include_directories(cep_test PRIVATE ${PROJECT_SOURCE_DIR}/cep/src)

# The same stage suites against the stage whose avx512 kernels run on emulated intrinsics (cep/CMakeLists.txt):
# the avx512 kernels checked on the AVX2 machines CI runs on.
swarmgrid_add_gtest(cep_avx512_emulated_test LABEL unit
  SOURCES cep_avx512_emulated_test.cpp cep_stage_test.cpp cep_differential_test.cpp cep_prediction_test.cpp
  LIBS swarmgrid::cep_avx512_emulated swarmgrid::testsupport)

swarmgrid_add_gtest(agents_test LABEL unit
  SOURCES agents_test.cpp agents_routes_test.cpp
  LIBS swarmgrid::agents swarmgrid::testsupport)

swarmgrid_add_gtest(runtime_test LABEL unit
  SOURCES runtime_test.cpp runtime_movingai_test.cpp runtime_swarm_test.cpp runtime_faults_test.cpp runtime_names_test.cpp runtime_speeds_test.cpp
  LIBS swarmgrid::approaches swarmgrid::testsupport)
# runtime_movingai_test reads data/movingai/ and scenarios/.
target_compile_definitions(runtime_test PRIVATE SWARMGRID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

swarmgrid_add_gtest(epl_fuzz_test LABEL fuzz
  SOURCES epl_fuzz_test.cpp
  LIBS swarmgrid::cep swarmgrid::testsupport)

swarmgrid_add_gtest(baselines_test LABEL unit
  SOURCES baselines_test.cpp offline_planners_test.cpp
  LIBS swarmgrid::baselines swarmgrid::testsupport)

swarmgrid_add_gtest(approaches_test LABEL unit
  SOURCES approaches_test.cpp
  LIBS swarmgrid::approaches swarmgrid::testsupport)

# The command line's exit codes and messages (tests/cli_test.sh).
add_test(NAME unit.cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${SWARMGRID_TEST_LAUNCHER} $<TARGET_FILE:swarmgrid>)
set_tests_properties(unit.cli PROPERTIES LABELS unit)

# The installed package used from outside the tree, and the Debian package (tests/consumer_test.sh). Release
# build only: a sanitized install would need the sanitizer in the consumer too.
if(SWARMGRID_SANITIZER STREQUAL "none")
  add_test(NAME package.consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${CMAKE_CXX_COMPILER})
  set_tests_properties(package.consumer PROPERTIES LABELS package TIMEOUT 600)
endif()

# The replay page in headless Chromium (tests/viewer_test.py): skipped, with a message, where chromium is
# missing. Release build only: the page is the same whatever the build, and a sanitized 10^4-drone run is slow.
if(SWARMGRID_SANITIZER STREQUAL "none")
  add_test(NAME browser.viewer COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.py $<TARGET_FILE:swarmgrid>)
  set_tests_properties(browser.viewer PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 900 RUN_SERIAL TRUE)
endif()
