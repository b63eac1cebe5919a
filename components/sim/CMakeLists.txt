# The SIL world, a neighbour of the vehicle and the dock (never below them): pure
# libraries (scenario, physics, sensor models, scenes; no DDS) and the simulator's
# components: the world, its GigE Vision camera, and its sonar backend for
# sonar_driver::SonarDriver (registered as `sim`).
find_package(OpenCV REQUIRED COMPONENTS core imgproc aruco calib3d)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
add_library(dockline_sim STATIC
  src/scenario.cpp
  src/briefing.cpp
  src/world.cpp
  src/fls_model.cpp
  src/scene.cpp
  src/camera_model.cpp
  src/sonar_sim_backend.cpp
)
target_include_directories(dockline_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dockline_sim PUBLIC dockline_base dockline_sonar_backends dockline_winch_controller
  Eigen3::Eigen ${OpenCV_LIBS})
target_include_directories(dockline_sim SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

dockline_add_component(sim SOURCES src/sim_component.cpp src/sonar_sim_backend_component.cpp src/oculus_server_component.cpp
  LIBS dockline_sim dockline_oculus)
dockline_add_component(sim_camera SOURCES src/sim_camera_component.cpp LIBS dockline_sim PkgConfig::ARAVIS)
