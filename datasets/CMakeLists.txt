# datasets/ layer: readers and writers of the shipped formats (DESIGN.md §4): CSV tables, run logs,
# parameter files (YAML / JSON through cv::FileStorage), atomic output files.
wmrid_layer(NAME datasets
  SOURCES
    src/error.cpp
    src/atomic_file.cpp
    src/csv.cpp
    src/params_io.cpp
    src/structured_file.cpp
    src/run_log.cpp
    src/robot_description.cpp
  DEPS wmrid::models opencv_core)
