# wmrid_fuzz_inputs: the per-target "one input" functions (fuzz_inputs.{hpp,cpp}), shared by the
# libFuzzer drivers (fuzz/, WMRID_FUZZ=ON, clang) and the corpus replay test (tests/reliability/,
# any compiler). Included by whichever of the two comes first.
if(NOT TARGET wmrid_fuzz_inputs)
  add_library(wmrid_fuzz_inputs STATIC ${PROJECT_SOURCE_DIR}/fuzz/fuzz_inputs.cpp)
  target_include_directories(wmrid_fuzz_inputs PUBLIC ${PROJECT_SOURCE_DIR}/fuzz)
  target_compile_features(wmrid_fuzz_inputs PUBLIC cxx_std_17)
  target_compile_definitions(wmrid_fuzz_inputs PRIVATE WMRID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(wmrid_fuzz_inputs PUBLIC wmrid::datasets wmrid::control wmrid::calibration wmrid::identification_config)
  wmrid_set_warnings(wmrid_fuzz_inputs)
endif()
