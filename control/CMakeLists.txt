# control/ layer: trajectory generation (Ch. 5), the controllers (Ch. 4), the closed-loop runner,
# tracking scores, feasibility and the before/after comparison (DESIGN.md §1). Reads no file itself:
# trajectory specs and tables come through datasets/.
wmrid_layer(NAME control
  SOURCES
    src/trajectory.cpp
    src/runner.cpp
    src/reference.cpp
    src/controllers.cpp
    src/feasibility.cpp
    src/scores.cpp
    src/tuning.cpp
    src/compare.cpp
    src/jobs.cpp
    src/output.cpp
    src/robot_jobs.cpp
    src/robot_trajectory.cpp
    src/robot_control.cpp
    src/robot_excitation.cpp
  DEPS wmrid::models wmrid::datasets)
