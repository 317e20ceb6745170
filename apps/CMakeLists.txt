# The wmrid command line: thin subcommands that parse arguments and call the layers.
add_executable(wmrid
  main.cpp
  cmd_simulate.cpp)
target_link_libraries(wmrid PRIVATE wmrid::models wmrid::datasets wmrid::control CLI11::CLI11)
wmrid_set_warnings(wmrid)
install(TARGETS wmrid EXPORT wmridTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
