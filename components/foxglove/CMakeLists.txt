# Foxglove: its well-known schemas (images.cpp, no DDS), dockline's messages converted to
# them (convert.cpp, used by the recorder), and the live WebSocket bridge.
add_library(dockline_foxglove STATIC src/images.cpp src/convert.cpp)
target_include_directories(dockline_foxglove PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dockline_foxglove PUBLIC dockline_base dockline_msgs)

# The live bridge: the WebSocket server (no DDS) and the protocol over DDS discovery.
find_package(PkgConfig REQUIRED)
pkg_check_modules(DOCKLINE_LWS REQUIRED IMPORTED_TARGET libwebsockets)
add_library(dockline_foxglove_bridge STATIC src/ws_server.cpp src/bridge.cpp)
target_link_libraries(dockline_foxglove_bridge PUBLIC dockline_foxglove dockline_recorder PRIVATE PkgConfig::DOCKLINE_LWS)

dockline_add_component(foxglove SOURCES src/bridge_component.cpp LIBS dockline_foxglove_bridge)
