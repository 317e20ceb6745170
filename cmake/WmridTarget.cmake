# Per-target settings shared by every layer: C++17, warnings, install rules.
function(wmrid_set_warnings target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  target_compile_options(${target} PRIVATE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>)
endfunction()

# wmrid_layer(NAME name [INTERFACE] SOURCES ... DEPS ... PRIVATE_DEPS ...)
# DEPS: what the layer's public headers need (PUBLIC); PRIVATE_DEPS: what only its sources use.
function(wmrid_layer)
  cmake_parse_arguments(L "INTERFACE" "NAME" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  set(target wmrid_${L_NAME})
  if(L_INTERFACE)
    add_library(${target} INTERFACE)
    target_compile_features(${target} INTERFACE cxx_std_17)
    target_include_directories(${target} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
    target_link_libraries(${target} INTERFACE ${L_DEPS})
  else()
    add_library(${target} STATIC ${L_SOURCES})
    target_compile_features(${target} PUBLIC cxx_std_17)
    target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
    target_link_libraries(${target} PUBLIC ${L_DEPS} PRIVATE ${L_PRIVATE_DEPS})
    wmrid_set_warnings(${target})
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${L_NAME})
  add_library(wmrid::${L_NAME} ALIAS ${target})
  install(TARGETS ${target} EXPORT wmridTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
