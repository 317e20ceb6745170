# Google Benchmark programs for the speed figures of the issues. Run from the project root:
#   ./build/bench/wmrid_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
add_executable(wmrid_bench bench_models.cpp)
target_link_libraries(wmrid_bench PRIVATE wmrid::models wmrid::datasets benchmark::benchmark)
wmrid_set_warnings(wmrid_bench)
add_executable(wmrid_bench_control bench_control.cpp)
target_link_libraries(wmrid_bench_control PRIVATE wmrid::control wmrid::datasets benchmark::benchmark)
wmrid_set_warnings(wmrid_bench_control)
add_executable(wmrid_bench_identification bench_identification.cpp)
target_link_libraries(wmrid_bench_identification PRIVATE wmrid::identification wmrid::control wmrid::datasets benchmark::benchmark)
wmrid_set_warnings(wmrid_bench_identification)
# The seed-spread study it shares with the reduced test (tests/identification/spread.hpp).
target_include_directories(wmrid_bench_identification PRIVATE ${PROJECT_SOURCE_DIR}/tests/identification)
add_executable(wmrid_bench_import bench_import.cpp)
target_link_libraries(wmrid_bench_import PRIVATE wmrid::datasets benchmark::benchmark)
wmrid_set_warnings(wmrid_bench_import)
add_executable(wmrid_bench_robot bench_robot.cpp)
target_link_libraries(wmrid_bench_robot PRIVATE wmrid::models wmrid::datasets benchmark::benchmark)
wmrid_set_warnings(wmrid_bench_robot)
