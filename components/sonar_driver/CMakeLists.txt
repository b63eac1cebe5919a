# The sonar driver: the backend interface and registry (a shared library, so the
# simulator's plugin and hardware backends register where the driver finds them; no
# DDS) and the component.
find_package(OpenCV REQUIRED COMPONENTS core)
add_library(dockline_sonar_backends SHARED src/sonar_backends.cpp)
target_include_directories(dockline_sonar_backends PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(dockline_sonar_backends SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(dockline_sonar_backends PUBLIC dockline_base ${OpenCV_LIBS})
dockline_add_component(sonar_driver SOURCES src/sonar_driver_component.cpp LIBS dockline_sonar_backends)
