# The SIL world: pure libraries (scenario, physics, sensor models, scenes) and the
# simulator component.
find_package(OpenCV REQUIRED COMPONENTS core imgproc aruco calib3d)
add_library(dockline_sim STATIC
  src/scenario.cpp
  src/world.cpp
  src/fls_model.cpp
  src/scene.cpp
  src/camera_model.cpp
)
target_include_directories(dockline_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dockline_sim PUBLIC dockline_core Eigen3::Eigen ${OpenCV_LIBS})
target_include_directories(dockline_sim SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

dockline_add_component(sim SOURCES src/sim_component.cpp LIBS dockline_sim)
