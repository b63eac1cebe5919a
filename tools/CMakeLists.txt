add_executable(dockline
  cli/main.cpp
  cli/cmd_launch.cpp
  cli/cmd_topic.cpp
  cli/cmd_param.cpp
  cli/cmd_bench.cpp
  cli/cmd_snapshot.cpp
  cli/bench_sim.cpp
  cli/bench_camera.cpp
  cli/bench_perception.cpp
  cli/approach.cpp
  cli/eval_perception.cpp
  cli/eval_table3.cpp
  cli/cmd_scenario.cpp
  cli/cmd_mission.cpp
  cli/cmd_montecarlo.cpp
  cli/cmd_faults.cpp
  cli/plot_trajectory.cpp
  cli/cmd_plot.cpp
  cli/cmd_record.cpp
  cli/cmd_security.cpp
  cli/topic_pub.cpp
  cli/eval_winch.cpp
)
target_include_directories(dockline PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_compile_definitions(dockline PRIVATE DOCKLINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
target_include_directories(dockline SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(dockline PRIVATE dockline_bringup dockline_core dockline_sim dockline_sonar_detector
  dockline_camera_detector dockline_fusion dockline_winch_controller dockline_recorder dockline_foxglove_bridge dockline_introspection
  dockline_guidance dockline_em_locator ${OpenCV_LIBS})
add_dependencies(dockline dockline_plugins)
