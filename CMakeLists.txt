cmake_minimum_required(VERSION 3.18)
project(wmrid VERSION 0.1.0 DESCRIPTION "Identification and calibration of differential-drive WMRs"
        LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)
# The layers are static libraries that the Python module (a shared object) links too.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# A compiler cache, where the machine has one, only speeds rebuilds; the build does not need it.
find_program(WMRID_CCACHE ccache)
if(WMRID_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${WMRID_CCACHE})
endif()

option(BUILD_TESTING "Build the GoogleTest suite" ON)
option(WMRID_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(WMRID_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WMRID_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(WMRID_PYTHON "Build the wmrid Python module (pybind11)" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.0 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(CLI11 REQUIRED)
find_package(Boost 1.70 REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(ZLIB REQUIRED)

include(cmake/WmridTarget.cmake)

# Generated data must be the same bits on any x86-64 machine (DESIGN.md §8): no -march=native,
# no fast-math, no FMA contraction.
add_compile_options($<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)

if(WMRID_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Before the layers: python/ and examples/ add their tests where they are built.
include(CTest)

add_subdirectory(models)
add_subdirectory(datasets)
add_subdirectory(report)
add_subdirectory(control)
add_subdirectory(calibration)
add_subdirectory(identification)
add_subdirectory(apps)
add_subdirectory(examples)
if(WMRID_PYTHON)
  add_subdirectory(python)
endif()

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(WMRID_FUZZ)
  enable_testing()  # the fuzz targets' short runs are CTest tests, also with -DBUILD_TESTING=OFF
  add_subdirectory(fuzz)
endif()
if(WMRID_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Installable, exported config: find_package(wmrid) gives wmrid::models, wmrid::datasets, ...
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(EXPORT wmridTargets NAMESPACE wmrid:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/wmrid)
configure_package_config_file(cmake/wmridConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/wmridConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/wmrid)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/wmridConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/wmridConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/wmridConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/wmrid)
