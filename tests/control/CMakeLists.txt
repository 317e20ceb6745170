# tests for control/
wmrid_test(test_trajectory SOURCES test_trajectory.cpp DEPS wmrid::control)
