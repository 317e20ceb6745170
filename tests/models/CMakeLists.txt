wmrid_test(test_dynamics SOURCES test_dynamics.cpp DEPS wmrid::models Ceres::ceres)
