add_library(dockline_fusion STATIC src/fusion.cpp src/dock_tracker.cpp src/fixes.cpp)
target_include_directories(dockline_fusion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dockline_fusion PUBLIC dockline_base Eigen3::Eigen)
dockline_add_component(fusion SOURCES src/fusion_component.cpp LIBS dockline_fusion)
