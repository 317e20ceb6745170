# identification/ layer: Ceres problems over logged runs (DESIGN.md §1, issue 5). equation_error.cpp
# and output_error.cpp hold the only autodiff instantiations (one functor each, dynamic size).
wmrid_layer(NAME identification
  SOURCES
    src/parameters.cpp
    src/config.cpp
    src/common.cpp
    src/equation_error.cpp
    src/output_error.cpp
    src/validation.cpp
  DEPS wmrid::models wmrid::datasets wmrid::report wmrid::control Ceres::ceres)
