# tests for control/
wmrid_test(test_trajectory SOURCES test_trajectory.cpp DEPS wmrid::control)
wmrid_test(test_controllers SOURCES test_controllers.cpp DEPS wmrid::control)
wmrid_test(test_scores SOURCES test_scores.cpp DEPS wmrid::control)
wmrid_test(test_cli_control SOURCES test_cli_control.cpp DEPS wmrid::control wmrid::test_cli)
add_dependencies(test_cli_control wmrid)
wmrid_test(test_robot_simulate SOURCES test_robot_simulate.cpp DEPS wmrid::control wmrid::datasets wmrid::test_cli)
add_dependencies(test_robot_simulate wmrid)
wmrid_test(test_robot_control SOURCES test_robot_control.cpp DEPS wmrid::control wmrid::datasets)
