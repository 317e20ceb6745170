# identification/ layer: Ceres problems over logged runs (DESIGN.md §1, issue 5). equation_error.cpp
# and output_error.cpp hold the only autodiff instantiations (one functor each, dynamic size).
# The named-parameter table and the config reader alone (no Ceres, no estimator): what the fuzz
# targets link, so that WMRID_FUZZ=ON does not compile the autodiff instantiations.
wmrid_layer(NAME identification_config
  SOURCES
    src/parameters.cpp
    src/config.cpp
  DEPS wmrid::models wmrid::datasets)
wmrid_layer(NAME identification
  SOURCES
    src/common.cpp
    src/equation_error.cpp
    src/output_error.cpp
    src/validation.cpp
  DEPS wmrid::identification_config wmrid::models wmrid::datasets wmrid::report wmrid::control Ceres::ceres)
