# report/ layer: the figures (OpenCV drawing -> PNG) and the HTML report of the results the other
# layers hand it (DESIGN.md §1, §10): it may use their result types, none of them uses it.
wmrid_layer(NAME report
  SOURCES
    src/plot.cpp
    src/png.cpp
    src/html.cpp
    src/calibration_figures.cpp
    src/compare_figures.cpp
    src/identification_plots.cpp
    src/identification_report.cpp
    src/compare_report.cpp
    src/demo_report.cpp
    src/robot_demo.cpp
  DEPS wmrid::calibration wmrid::control wmrid::identification opencv_core
  PRIVATE_DEPS opencv_imgproc ZLIB::ZLIB)
