# identification/ tests: the runs are generated in the tests on truth.yaml (tests/identification/runs.hpp).
wmrid_test(test_identification
  SOURCES
    test_equation_error.cpp
    test_output_error.cpp
    test_inverse_fisher.cpp
    test_estimator_stages.cpp
    test_normal_equations.cpp
  DEPS wmrid::identification wmrid::control wmrid::datasets Ceres::ceres wmrid::identification_internal)
wmrid_test(test_cli_identify
  SOURCES
    test_cli_identify.cpp
  DEPS wmrid::identification wmrid::control wmrid::datasets wmrid::test_cli)
add_dependencies(test_cli_identify wmrid)
wmrid_test(test_identify_golden
  SOURCES
    test_golden.cpp
  DEPS wmrid::identification wmrid::datasets nlohmann_json::nlohmann_json wmrid::test_cli)
add_dependencies(test_identify_golden wmrid)
wmrid_test(test_identify_verdicts
  SOURCES
    test_verdicts.cpp
  DEPS wmrid::control wmrid::datasets nlohmann_json::nlohmann_json wmrid::test_cli)
add_dependencies(test_identify_verdicts wmrid)
wmrid_test(test_base_parameters
  SOURCES
    test_base_parameters.cpp
  DEPS wmrid::identification wmrid::datasets)
wmrid_test(test_robot_config
  SOURCES
    test_robot_config.cpp
  DEPS wmrid::identification wmrid::datasets nlohmann_json::nlohmann_json opencv_core wmrid::test_cli)
add_dependencies(test_robot_config wmrid)
wmrid_test(test_robot_equation_error
  SOURCES
    test_robot_equation_error.cpp
  DEPS wmrid::identification wmrid::datasets)
wmrid_test(test_gravity
  SOURCES
    test_gravity.cpp
  DEPS wmrid::identification wmrid::control wmrid::datasets)
wmrid_test(test_robot_identify
  SOURCES
    test_robot_identify.cpp
  DEPS wmrid::identification wmrid::control wmrid::datasets)
wmrid_test(test_robot_identify_cli
  SOURCES
    test_robot_identify_cli.cpp
  DEPS wmrid::control wmrid::datasets nlohmann_json::nlohmann_json wmrid::test_cli)
add_dependencies(test_robot_identify_cli wmrid)
wmrid_test(test_calibration_covariance
  SOURCES
    test_calibration_covariance.cpp
  DEPS wmrid::identification wmrid::calibration wmrid::control wmrid::datasets)
