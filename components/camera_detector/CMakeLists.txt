find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d aruco)
add_library(dockline_camera_detector STATIC src/camera_detector.cpp)
target_include_directories(dockline_camera_detector PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_SOURCE_DIR}/components/sim/include)
target_include_directories(dockline_camera_detector SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(dockline_camera_detector PUBLIC Eigen3::Eigen ${OpenCV_LIBS})
dockline_add_component(camera_detector SOURCES src/camera_detector_component.cpp LIBS dockline_camera_detector)
