# tests for report/ (imgcodecs only here: it decodes what the report's own PNG encoder writes)
wmrid_test(test_plot SOURCES test_plot.cpp DEPS wmrid::report opencv_imgcodecs)
wmrid_test(test_png SOURCES test_png.cpp DEPS wmrid::report opencv_imgcodecs opencv_imgproc)
