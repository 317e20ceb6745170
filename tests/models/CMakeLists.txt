wmrid_test(test_dynamics SOURCES test_dynamics.cpp DEPS wmrid::models Ceres::ceres)
wmrid_test(test_robot_concic3 SOURCES test_robot_concic3.cpp DEPS wmrid::models)
wmrid_test(test_robot_closed_forms SOURCES test_robot_closed_forms.cpp DEPS wmrid::models)
wmrid_test(test_robot_checks SOURCES test_robot_checks.cpp DEPS wmrid::models wmrid::datasets Ceres::ceres)
