# The ground floor: no DDS. Parameters and Error, frames and mounts, the camera model
# (eq. 5-6 with plumb_bob distortion, ROI and binning), the dock's geometry, the RNG.
# Used by the algorithm libraries, the simulator and core alike.
add_library(dockline_base SHARED
  src/params.cpp
  src/frames.cpp
  src/camera_model.cpp)
target_include_directories(dockline_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dockline_base PUBLIC yaml-cpp Eigen3::Eigen)
