# Reliability (issue 7): the fuzz corpora replayed in the normal build, and the bad-input corpus
# of tests/data/bad/ run through the wmrid command line.
include(${PROJECT_SOURCE_DIR}/fuzz/inputs.cmake)
wmrid_test(test_fuzz_regressions SOURCES test_fuzz_regressions.cpp DEPS wmrid_fuzz_inputs)
wmrid_test(test_bad_inputs SOURCES test_bad_inputs.cpp DEPS wmrid::datasets wmrid::control)
target_include_directories(test_bad_inputs PRIVATE ${PROJECT_SOURCE_DIR}/tests/apps)
add_dependencies(test_bad_inputs wmrid)
wmrid_test(test_outputs SOURCES test_outputs.cpp DEPS wmrid::datasets)
target_include_directories(test_outputs PRIVATE ${PROJECT_SOURCE_DIR}/tests/apps)
add_dependencies(test_outputs wmrid)
