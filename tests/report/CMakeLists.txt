# tests for report/
wmrid_test(test_plot SOURCES test_plot.cpp DEPS wmrid::report)
