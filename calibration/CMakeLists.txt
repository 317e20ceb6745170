# calibration/ layer: Ceres fits of the bench calibrations of thesis Appendix B (DESIGN.md §1):
# DAC - amplifier lines, no-load actuator friction curves, the torque constant; the synthetic
# bench-data generator. Its figures are drawn in report/ (calibration_figures.hpp).
wmrid_layer(NAME calibration
  SOURCES
    src/robust_fit.cpp
    src/drives.cpp
    src/amplifier.cpp
    src/noload.cpp
    src/bench_generator.cpp
    src/format.cpp
    src/calibrate.cpp
    src/calibration_output.cpp
  DEPS wmrid::models wmrid::datasets Ceres::ceres)
