# control/ layer: trajectory generation (Ch. 5); controllers and the closed-loop runner join this
# source list (DESIGN.md §1). opencv_core for the cv::FileStorage spec reader.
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
  DEPS wmrid::models wmrid::datasets opencv_core)
