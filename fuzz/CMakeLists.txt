# libFuzzer targets for every reader. Built only with WMRID_FUZZ=ON and clang; `make
# fuzz-smoke` (part of `make test`) does the first two steps and runs `ctest -L fuzz`:
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DWMRID_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#         -DWMRID_BUILD_BENCH=OFF -DBUILD_TESTING=OFF
#   cmake --build build-fuzz --target wmrid_fuzz_all
#   build-fuzz/fuzz/fuzz_csv -max_total_time=300 -timeout=10 -rss_limit_mb=2048 fuzz/corpus/csv
# The per-target "one input" functions live in fuzz_inputs.cpp (library wmrid_fuzz_inputs), which
# tests/reliability also links so the normal build replays the corpora (test_fuzz_regressions).
# A new reader: one line in the table of fuzz_inputs.cpp, one wmrid_fuzz_target() line below,
# seeds in corpus/<name>/.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "WMRID_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()

# Coverage instrumentation for the fuzzed code (the project's own libraries, all of which are
# compiled from here down); the sanitizers ride along unless WMRID_SANITIZE already added them.
set(WMRID_FUZZ_FLAGS -fsanitize=fuzzer-no-link)
if(NOT WMRID_SANITIZE)
  list(APPEND WMRID_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/inputs.cmake)
# Every compiled layer gets the instrumentation; anything that links one (tests, the CLI) links the
# runtimes. Layers not built yet (or header-only) are skipped, so a new one is picked up by name.
foreach(layer wmrid_datasets wmrid_control wmrid_calibration wmrid_identification_config wmrid_identification
              wmrid_fuzz_inputs)
  if(TARGET ${layer})
    get_target_property(type ${layer} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      target_compile_options(${layer} PRIVATE ${WMRID_FUZZ_FLAGS})
      target_link_options(${layer} INTERFACE ${WMRID_FUZZ_FLAGS})
    endif()
  endif()
endforeach()

add_custom_target(wmrid_fuzz_all)

function(wmrid_fuzz_target name)
  add_executable(fuzz_${name} fuzz_driver.cpp)
  target_compile_definitions(fuzz_${name} PRIVATE WMRID_FUZZ_TARGET="${name}")
  target_link_libraries(fuzz_${name} PRIVATE wmrid_fuzz_inputs)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_options(fuzz_${name} PRIVATE ${WMRID_FUZZ_FLAGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  wmrid_set_warnings(fuzz_${name})
  add_dependencies(wmrid_fuzz_all fuzz_${name})
  # Short regression run (part of `make test` when WMRID_FUZZ is on): every seed and every saved
  # crash once, then a few seconds of fuzzing from them in a scratch copy of the corpus.
  add_test(NAME fuzz_${name}_regressions
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:fuzz_${name}> -DNAME=${name}
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/run_${name}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_regressions.cmake
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(fuzz_${name}_regressions PROPERTIES TIMEOUT 120 LABELS fuzz)
endfunction()

wmrid_fuzz_target(csv)
wmrid_fuzz_target(run_log)
wmrid_fuzz_target(params_yaml)
wmrid_fuzz_target(params_json)
wmrid_fuzz_target(trajectory_yaml)
wmrid_fuzz_target(trajectory_json)
wmrid_fuzz_target(preset)
wmrid_fuzz_target(amplifier)
wmrid_fuzz_target(noload)
wmrid_fuzz_target(identify_config)
wmrid_fuzz_target(import_mapping)
wmrid_fuzz_target(cdr)
wmrid_fuzz_target(mcap)
wmrid_fuzz_target(robot_yaml)
wmrid_fuzz_target(robot_json)
