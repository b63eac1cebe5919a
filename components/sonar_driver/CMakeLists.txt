# The sonar driver: the backend interface and registry (a shared library, so the
# simulator's plugin and hardware backends register where the driver finds them; no
# DDS), the Oculus protocol codec (no DDS, no sockets), and the component with its
# hardware backend `oculus`.
find_package(OpenCV REQUIRED COMPONENTS core)
add_library(dockline_sonar_backends SHARED src/sonar_backends.cpp)
target_include_directories(dockline_sonar_backends PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(dockline_sonar_backends SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(dockline_sonar_backends PUBLIC dockline_base ${OpenCV_LIBS})
add_library(dockline_oculus STATIC src/oculus.cpp)
target_include_directories(dockline_oculus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
dockline_add_component(sonar_driver SOURCES src/sonar_driver_component.cpp src/oculus_backend_component.cpp
  LIBS dockline_sonar_backends dockline_oculus)
