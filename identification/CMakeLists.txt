# identification/ layer: Ceres problems over logged runs (DESIGN.md §1). The model's Jet arithmetic
# is instantiated in translation units of its own (equation_error_rows_*.cpp, output_error_*.cpp),
# one scalar type each, so that no translation unit compiles it twice.
# The named-parameter table and the config reader alone (no Ceres, no estimator): what the fuzz
# targets link, so that WMRID_FUZZ=ON does not compile the autodiff instantiations.
wmrid_layer(NAME identification_config
  SOURCES
    src/parameters.cpp
    src/config.cpp
  DEPS wmrid::models wmrid::datasets Ceres::ceres)
# Public headers need models, datasets and nlohmann (json.hpp); Ceres only in src/ (the public
# headers forward-declare ceres::CostFunction).
wmrid_layer(NAME identification
  SOURCES
    src/common.cpp
    src/estimates.cpp
    src/identifiability.cpp
    src/information.cpp
    src/information_jackknife.cpp
    src/information_leverage.cpp
    src/instrumental_variables.cpp
    src/condition_runs.cpp
    src/equation_error.cpp
    src/equation_error_noise.cpp
    src/equation_error_normal.cpp
    src/equation_error_problem.cpp
    src/equation_error_rows_double.cpp
    src/equation_error_rows_jet.cpp
    src/equation_error_rows_jet4.cpp
    src/solver_threads.cpp
    src/swing_instruments.cpp
    src/output_error.cpp
    src/output_error_noise.cpp
    src/output_error_sensitivity.cpp
    src/output_error_segment_double.cpp
    src/output_error_segment_jet.cpp
    src/shooting_segments.cpp
    src/validation.cpp
    src/calibration_covariance.cpp
    src/calibration_sensitivity.cpp
    src/pipeline.cpp
    src/json.cpp
    src/text_report.cpp
    src/base_parameters.cpp
    src/robot_config.cpp
    src/robot_equation_error.cpp
    src/robot_identify.cpp
    src/robot_identify_config.cpp
  DEPS wmrid::identification_config wmrid::models wmrid::datasets nlohmann_json::nlohmann_json)
target_link_libraries(wmrid_identification PRIVATE Ceres::ceres)
# What the estimators share and tests check alone (not installed API): internal/wmrid/identification/
# internal.hpp. The sources include it as "internal.hpp"; tests reach it as
# "wmrid/identification/internal.hpp" through the test-only target wmrid::identification_internal.
target_include_directories(wmrid_identification PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/internal/wmrid/identification)
add_library(wmrid_identification_internal INTERFACE)
target_include_directories(wmrid_identification_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_link_libraries(wmrid_identification_internal INTERFACE wmrid::identification Ceres::ceres)
add_library(wmrid::identification_internal ALIAS wmrid_identification_internal)
