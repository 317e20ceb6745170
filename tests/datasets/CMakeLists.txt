# datasets/ tests: CSV, run log, parameter files, the YAML/JSON opener, atomic writes. Fixtures in tests/data/datasets/.
wmrid_test(datasets_test
  SOURCES
    atomic_file_test.cpp
    csv_test.cpp
    params_io_test.cpp
    run_log_test.cpp
    structured_file_test.cpp
  DEPS wmrid::datasets)
wmrid_test(concic3_test SOURCES concic3_test.cpp DEPS wmrid::datasets wmrid::control wmrid::models)
wmrid_test(import_test SOURCES import_test.cpp DEPS wmrid::datasets)
wmrid_test(robot_description_test SOURCES robot_description_test.cpp DEPS wmrid::datasets wmrid::models)
