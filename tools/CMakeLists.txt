add_executable(dockline
  cli/main.cpp
  cli/cmd_launch.cpp
  cli/cmd_topic.cpp
  cli/cmd_param.cpp
  cli/cmd_bench.cpp
)
target_link_libraries(dockline PRIVATE dockline_bringup dockline_core)
add_dependencies(dockline dockline_plugins)
