add_library(dockline_bringup STATIC src/launch.cpp src/runner.cpp src/spawn.cpp)
target_include_directories(dockline_bringup PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(dockline_bringup PRIVATE DOCKLINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(dockline_bringup PUBLIC dockline_core)
