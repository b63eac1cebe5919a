# The docking sequence (paper §4): a pure state machine library and its component.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(dockline_guidance STATIC src/docking_sequence.cpp src/state_graph_png.cpp)
target_include_directories(dockline_guidance PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(dockline_guidance SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(dockline_guidance PUBLIC Eigen3::Eigen dockline_base PRIVATE ${OpenCV_LIBS})

dockline_add_component(guidance SOURCES src/guidance_component.cpp LIBS dockline_guidance)
