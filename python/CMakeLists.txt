# The wmrid Python module (DESIGN.md §10): pybind11 bindings of the library's entry points, built
# into ${CMAKE_CURRENT_BINARY_DIR}/wmrid (import it with PYTHONPATH=build/python). The Debian
# interpreter is the one whose numpy, pytest and matplotlib scripts/install-deps.sh installs.
if(NOT DEFINED PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3)
endif()
find_package(pybind11 2.6 REQUIRED)

# NO_EXTRAS: no link-time optimisation (minutes of serial LTRANS on 2 cores for no measured gain).
pybind11_add_module(wmrid_python NO_EXTRAS src/module.cpp)
set_target_properties(wmrid_python PROPERTIES OUTPUT_NAME _wmrid
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/wmrid)
target_link_libraries(wmrid_python PRIVATE wmrid::models wmrid::datasets wmrid::control wmrid::calibration
                      wmrid::identification)
wmrid_set_warnings(wmrid_python)
# The package's Python part next to the extension.
configure_file(wmrid/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/wmrid/__init__.py COPYONLY)

if(BUILD_TESTING)
  add_test(NAME python_tests
           COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_tests PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};WMRID_BIN=$<TARGET_FILE:wmrid>"
                       TIMEOUT 600)
endif()
