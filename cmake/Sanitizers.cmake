# One validated option chooses the sanitizer; nothing else in the build inspects CMAKE_CXX_FLAGS.
set(SWARMGRID_SANITIZER "none" CACHE STRING "Sanitizer build: none, thread, address-undefined, fuzzer")
set_property(CACHE SWARMGRID_SANITIZER PROPERTY STRINGS none thread address-undefined fuzzer)

if(SWARMGRID_SANITIZER STREQUAL "thread")
  add_compile_options(-fsanitize=thread -g -O1 -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  add_compile_definitions(SWARMGRID_TSAN=1)
elseif(SWARMGRID_SANITIZER STREQUAL "address-undefined")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -g -O1 -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined)
  add_compile_definitions(SWARMGRID_ASAN=1)
elseif(SWARMGRID_SANITIZER STREQUAL "fuzzer")
  # libFuzzer's coverage instrumentation everywhere, ASan and UBSan with it; the fuzz targets alone link
  # the fuzzer itself (fuzz/CMakeLists.txt). Clang only.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SWARMGRID_SANITIZER=fuzzer needs clang (the fuzz preset sets clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1 -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined)
  add_compile_definitions(SWARMGRID_ASAN=1 SWARMGRID_FUZZING=1)
elseif(NOT SWARMGRID_SANITIZER STREQUAL "none")
  message(FATAL_ERROR "SWARMGRID_SANITIZER='${SWARMGRID_SANITIZER}' is not one of: none, thread, address-undefined, fuzzer")
endif()

# Sanitized binaries run a reduced workload (the same tests, fewer operations) so that CI stays short.
if(SWARMGRID_SANITIZER STREQUAL "none")
  set(SWARMGRID_DEFAULT_STRESS_SCALE 1)
else()
  set(SWARMGRID_DEFAULT_STRESS_SCALE 0.1)
endif()
