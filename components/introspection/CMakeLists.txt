# introspection: decoding samples of types this program was not compiled with, from the
# XTypes type information that Cyclone's type discovery delivers. The decoder
# (dynamic_type, dynamic_cdr, value_format) the ROS 2 .msg and OMG IDL
# schema parsers (ros2msg, omgidl) are plain C++; type_object reads Cyclone's
# TypeObject structs; discovered_topic is the thin DDS part.
add_library(dockline_introspection STATIC
  src/dynamic_type.cpp
  src/dynamic_cdr.cpp
  src/value_format.cpp
  src/ros2msg.cpp
  src/omgidl.cpp
  src/type_object.cpp
  src/discovered_topic.cpp)
target_include_directories(dockline_introspection PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dockline_introspection PUBLIC CycloneDDS::ddsc dockline_msgs)
target_compile_features(dockline_introspection PUBLIC cxx_std_20)
set_target_properties(dockline_introspection PROPERTIES POSITION_INDEPENDENT_CODE ON)
