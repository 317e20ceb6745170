# calibration/ tests: residuals and fit statistics, the amplifier and no-load fits, the shipped
# bench data against thesis Appendix B, and the `wmrid calibrate` command line (needs WMRID_BIN).
wmrid_test(test_calibration
  SOURCES
    test_robust_fit.cpp
    test_amplifier_noload.cpp
    test_shipped_data.cpp
  DEPS wmrid::calibration wmrid::datasets)
wmrid_test(test_calibrate_cli SOURCES test_calibrate_cli.cpp DEPS wmrid::datasets wmrid::control nlohmann_json::nlohmann_json)
add_dependencies(test_calibrate_cli wmrid)
target_include_directories(test_calibrate_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests/identification)  # robot_runs.hpp
# Any described robot's bench calibration, its overlay on the description and its use by the
# identification (tests/identification's synthetic robot runs).
wmrid_test(test_calibrate_robot SOURCES test_calibrate_robot.cpp
  DEPS wmrid::calibration wmrid::identification wmrid::control wmrid::datasets)
target_include_directories(test_calibrate_robot PRIVATE ${PROJECT_SOURCE_DIR}/tests/identification)
