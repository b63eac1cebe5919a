cmake_minimum_required(VERSION 3.25)
project(dockline VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# Everything runnable lands in build/bin; component plugins in build/lib/dockline
# (found at run time relative to the executable: <bin>/../lib/dockline).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(DOCKLINE_PLUGIN_DIR ${CMAKE_BINARY_DIR}/lib/dockline)
set(DOCKLINE_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/lib/dockline-test)

find_package(CycloneDDS REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

add_compile_options(
  "$<$<COMPILE_LANGUAGE:CXX>:-Wall;-Wextra;-Wpedantic;-Wno-missing-field-initializers>"
  # GCC 12 false positive inside yaml-cpp 0.7 headers
  "$<$<COMPILE_LANGUAGE:CXX>:-Wno-dangling-pointer>")

# Registers a component plugin: a shared library loaded by name at run time.
function(dockline_add_component target)
  cmake_parse_arguments(ARG "TEST" "" "SOURCES;LIBS" ${ARGN})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE dockline_core ${ARG_LIBS})
  if(ARG_TEST)
    set(dir ${DOCKLINE_TEST_PLUGIN_DIR})
  else()
    set(dir ${DOCKLINE_PLUGIN_DIR})
  endif()
  set_target_properties(${target} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${dir} PREFIX "libdockline_")
  add_dependencies(dockline_plugins ${target})
endfunction()
add_custom_target(dockline_plugins)

add_subdirectory(idl)
add_subdirectory(components)
add_subdirectory(bringup)
add_subdirectory(tools)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
