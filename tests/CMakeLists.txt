find_package(GTest REQUIRED)
include(GoogleTest)

# wmrid_test(name SOURCES ... DEPS ...): one GoogleTest executable, discovered by CTest, run from
# the project root so tests can read datasets/ and tests/data/ by relative path.
function(wmrid_test name)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main)
  wmrid_set_warnings(${name})
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "WMRID_BIN=$<TARGET_FILE_DIR:wmrid>/wmrid;WMRID_BUILD=${PROJECT_BINARY_DIR}")
endfunction()

# Test-only: the command-line runner of tests/apps/cli_util.hpp, for the tests of every folder
# that run the built `wmrid` (include it as "cli_util.hpp").
add_library(wmrid_test_cli INTERFACE)
target_include_directories(wmrid_test_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/apps)
add_library(wmrid::test_cli ALIAS wmrid_test_cli)

add_subdirectory(models)
add_subdirectory(datasets)
add_subdirectory(report)
add_subdirectory(control)
add_subdirectory(calibration)
add_subdirectory(identification)
add_subdirectory(apps)
add_subdirectory(reliability)

# DESIGN.md §1's layer arrows (scripts/check-layers.sh), and that the check fails, naming file and
# line, on planted arrows the table forbids.
add_test(NAME check_layers COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-layers.sh ${PROJECT_SOURCE_DIR})
add_test(NAME check_layers_fails_on_planted_arrows COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/test-check-layers.sh)
# apps/ stays a thin command line: under 1,200 lines in all, no function over 80 lines
# (scripts/function-lengths.py), and the measure sees a planted 82-line function.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME apps_stay_thin
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/function-lengths.py apps --max 80 --max-total 1200
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME function_lengths_names_a_long_function
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/function-lengths.py
                 tests/data/function_lengths/long_function.cpp --max 80
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(function_lengths_names_a_long_function PROPERTIES
                     PASS_REGULAR_EXPRESSION "long_function.cpp:3 Long has 82 lines \\(more than 80\\)")
