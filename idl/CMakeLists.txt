# dockline_msgs: the message types. idlc turns the .idl files into C types and topic
# descriptors (with type information); gen_reflection.py turns the same files into field
# tables and IDL schemas for reflect.hpp. Users write
#   #include "dockline_msgs/sensors.h"   (or "dockline/msgs.hpp" for all of them)
#   #include "dockline/reflect.hpp"
# and link dockline_msgs.

get_property(_dockline_langs GLOBAL PROPERTY ENABLED_LANGUAGES)
if(NOT "C" IN_LIST _dockline_langs)
  enable_language(C)  # idlc's output is C
endif()
if(NOT TARGET CycloneDDS::ddsc OR NOT COMMAND idlc_generate)
  find_package(CycloneDDS REQUIRED GLOBAL)
endif()
if(NOT TARGET Python3::Interpreter)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
endif()

# One theme per file; core.idl first (the others include it).
set(DOCKLINE_MSGS_IDL
  dockline_msgs/core.idl
  dockline_msgs/sensors.idl
  dockline_msgs/navigation.idl
  dockline_msgs/perception.idl
  dockline_msgs/guidance.idl
  dockline_msgs/dock.idl
  dockline_msgs/safety.idl
  dockline_msgs/sim.idl)
list(TRANSFORM DOCKLINE_MSGS_IDL PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE _idl_files)

# Writes ${CMAKE_CURRENT_BINARY_DIR}/dockline_msgs/<name>.{c,h}; every file is regenerated
# when any .idl changes.
idlc_generate(TARGET dockline_msgs_idl
  FILES ${_idl_files}
  BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR}
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}
  DEFAULT_EXTENSIBILITY final)
get_target_property(_idl_generated dockline_msgs_idl INTERFACE_SOURCES)

set(_reflection ${CMAKE_CURRENT_BINARY_DIR}/generated/dockline_msgs_reflection.cpp)
add_custom_command(
  OUTPUT ${_reflection}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/gen_reflection.py
          --base-dir ${CMAKE_CURRENT_SOURCE_DIR} --header dockline/msgs.hpp
          -o ${_reflection} ${_idl_files}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_reflection.py ${_idl_files}
  COMMENT "Generating dockline_msgs reflection tables"
  VERBATIM)

add_library(dockline_msgs SHARED
  ${_idl_generated}
  ${_reflection}
  reflect_print.cpp
  include/dockline/msgs.hpp
  include/dockline/reflect.hpp)
# The generated headers exist before anything of this target, or of a target linking
# it, is compiled.
add_dependencies(dockline_msgs dockline_msgs_idl_generate)
target_include_directories(dockline_msgs PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dockline_msgs PUBLIC CycloneDDS::ddsc)
target_compile_features(dockline_msgs PUBLIC cxx_std_20)
set_target_properties(dockline_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
