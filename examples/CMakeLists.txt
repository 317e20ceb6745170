# Programs that use wmrid as a library, built with the rest so that they keep compiling; the C++
# example of the README is identify_shipped_runs.cpp.
add_executable(wmrid_example_identify identify_shipped_runs.cpp)
target_link_libraries(wmrid_example_identify PRIVATE wmrid::calibration wmrid::identification wmrid::datasets)
wmrid_set_warnings(wmrid_example_identify)
if(BUILD_TESTING)
  # It runs on the shipped data and prints the identified effective mass.
  add_test(NAME example_identify COMMAND wmrid_example_identify datasets/concic3 ${CMAKE_CURRENT_BINARY_DIR}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(example_identify PROPERTIES PASS_REGULAR_EXPRESSION "base\\.effective_mass_kg +[0-9]")
endif()
