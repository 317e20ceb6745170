# report/ layer: plots drawn with OpenCV and written as PNG (DESIGN.md §1). Takes plain vectors:
# no Ceres, no other wmrid layer.
wmrid_layer(NAME report SOURCES src/plot.cpp src/html.cpp src/identification_plots.cpp DEPS opencv_core opencv_imgproc opencv_imgcodecs)
