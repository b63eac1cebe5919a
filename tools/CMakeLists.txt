set(_cli_sources
  cli/main.cpp
  cli/cmd_launch.cpp
  cli/cmd_topic.cpp
  cli/cmd_param.cpp
  cli/cmd_bench.cpp
  cli/cmd_snapshot.cpp
  cli/bench_sim.cpp
  cli/bench_perception.cpp
  cli/eval_perception.cpp
  cli/cmd_scenario.cpp
  cli/cmd_mission.cpp
  cli/plot_trajectory.cpp
  cli/cmd_plot.cpp
  cli/cmd_record.cpp
  cli/eval_winch.cpp
)
# A partial developer build (DOCKLINE_SKIP_COMPONENTS) replaces the commands of a
# skipped component with ones that say so (cmd_topic.cpp: the committed version).
set(_skip_record "int cmd_record(Args){throw Error(\"not in this build\");} int cmd_bag(Args){throw Error(\"not in this build\");} int cmd_play(Args){throw Error(\"not in this build\");} int bench_record(Args&){throw Error(\"not in this build\");}")
set(_skip_winch "int eval_winch(Args&){throw Error(\"not in this build\");}")
foreach(pair "recorder:cli/cmd_record.cpp:_skip_record" "winch_controller:cli/eval_winch.cpp:_skip_winch" "introspection:cli/cmd_topic.cpp")
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 comp)
  list(GET pair 1 src)
  list(LENGTH pair n)
  if(comp IN_LIST DOCKLINE_SKIP_COMPONENTS)
    get_filename_component(base ${src} NAME)
    if(n GREATER 2)
      list(GET pair 2 var)
      set(body "#include \"cli.hpp\"\n#include \"dockline/base/error.hpp\"\nnamespace dockline::cli { ${${var}} }\n")
    else()
      execute_process(COMMAND git show HEAD:tools/${src} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE body)
    endif()
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/skipped_${base} "${body}")
    list(REMOVE_ITEM _cli_sources ${src})
    list(APPEND _cli_sources ${CMAKE_CURRENT_BINARY_DIR}/skipped_${base})
  endif()
endforeach()
add_executable(dockline ${_cli_sources})
target_include_directories(dockline PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_compile_definitions(dockline PRIVATE DOCKLINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
target_include_directories(dockline SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(dockline PRIVATE dockline_bringup dockline_core dockline_sim dockline_sonar_detector dockline_camera_detector dockline_fusion ${OpenCV_LIBS})
add_dependencies(dockline dockline_plugins)

# Libraries of the newer components, linked when their folder defines them
# (one block per component; each block is edited only by that component's author).
# --- winch_controller ---
if(TARGET dockline_winch_controller)
  target_link_libraries(dockline PRIVATE dockline_winch_controller)
endif()
# --- recorder ---
if(TARGET dockline_recorder)
  target_link_libraries(dockline PRIVATE dockline_recorder)
endif()
# --- introspection ---
if(TARGET dockline_introspection)
  target_link_libraries(dockline PRIVATE dockline_introspection)
endif()
# --- guidance / em_locator ---
if(TARGET dockline_guidance)
  target_link_libraries(dockline PRIVATE dockline_guidance)
endif()
if(TARGET dockline_em_locator)
  target_link_libraries(dockline PRIVATE dockline_em_locator)
endif()
