# The wmrid command line: thin subcommands that parse arguments and call the layers.
add_executable(wmrid
  main.cpp
  app.cpp
  cmd_demo.cpp
  cmd_compare.cpp
  cmd_simulate.cpp
  cmd_calibrate.cpp
  cmd_trajectory.cpp
  cmd_run.cpp
  cmd_score.cpp
  cmd_identify.cpp
  cmd_import.cpp
  cmd_convert.cpp)
target_link_libraries(wmrid PRIVATE wmrid::models wmrid::datasets wmrid::control wmrid::calibration wmrid::report wmrid::identification CLI11::CLI11)
wmrid_set_warnings(wmrid)
install(TARGETS wmrid EXPORT wmridTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
