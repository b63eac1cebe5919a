find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
find_package(OpenCV REQUIRED COMPONENTS core)

# The hardware side (Aravis) and the calibration reader: no DDS.
add_library(dockline_camera_driver_lib STATIC aravis_camera.cpp camera_calibration.cpp)
target_include_directories(dockline_camera_driver_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(dockline_camera_driver_lib SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(dockline_camera_driver_lib PRIVATE PkgConfig::ARAVIS ${OpenCV_LIBS})

dockline_add_component(camera_driver SOURCES camera_driver_component.cpp LIBS dockline_camera_driver_lib)
