# datasets/ layer: readers and writers of the shipped formats (DESIGN.md §4): CSV tables, run logs,
# parameter files (YAML / JSON through cv::FileStorage), atomic output files; the importer of
# foreign logs (CSV with a mapping file, rosbag2 sqlite3 and MCAP bags) and the data-quality report.
wmrid_layer(NAME datasets
  SOURCES
    src/error.cpp
    src/atomic_file.cpp
    src/csv.cpp
    src/params_io.cpp
    src/structured_file.cpp
    src/log_folder.cpp
    src/run_log.cpp
    src/trajectory_files.cpp
    src/quality.cpp
    src/import_mapping.cpp
    src/import_csv.cpp
    src/import.cpp
    src/cdr.cpp
    src/mcap.cpp
    src/import_rosbag.cpp
    src/robot_description.cpp
    src/robot_log.cpp
    src/robot_description_write.cpp
  DEPS wmrid::models nlohmann_json::nlohmann_json opencv_core)
# Bags only: private, no public header needs them (Debian libsqlite3-dev, libzstd-dev, liblz4-dev).
find_path(WMRID_SQLITE3_INCLUDE sqlite3.h REQUIRED)
find_library(WMRID_SQLITE3_LIB sqlite3 REQUIRED)
find_path(WMRID_ZSTD_INCLUDE zstd.h REQUIRED)
find_library(WMRID_ZSTD_LIB zstd REQUIRED)
find_path(WMRID_LZ4_INCLUDE lz4frame.h REQUIRED)
find_library(WMRID_LZ4_LIB lz4 REQUIRED)
target_include_directories(wmrid_datasets PRIVATE ${WMRID_SQLITE3_INCLUDE} ${WMRID_ZSTD_INCLUDE} ${WMRID_LZ4_INCLUDE})
target_link_libraries(wmrid_datasets PRIVATE ${WMRID_SQLITE3_LIB} ${WMRID_ZSTD_LIB} ${WMRID_LZ4_LIB})
# The CSV reader's number parser (header-only, Debian libfast-float-dev).
find_path(WMRID_FAST_FLOAT_INCLUDE fast_float/fast_float.h REQUIRED)
target_include_directories(wmrid_datasets PRIVATE ${WMRID_FAST_FLOAT_INCLUDE})
