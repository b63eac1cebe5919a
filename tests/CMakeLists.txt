find_package(Catch2 REQUIRED)
include(Catch)

dockline_add_component(test_components TEST SOURCES components/test_components.cpp)

add_library(dockline_test_main STATIC support/test_main.cpp support/test_support.cpp)
target_include_directories(dockline_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(dockline_test_main PUBLIC Catch2::Catch2 dockline_bringup dockline_core)
target_compile_definitions(dockline_test_main PUBLIC
  DOCKLINE_BIN="$<TARGET_FILE:dockline>"
  DOCKLINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  DOCKLINE_TEST_PLUGIN_DIR="${DOCKLINE_TEST_PLUGIN_DIR}")

# Each test executable gets its own DDS domain, so parallel tests never hear each other;
# DDS stays on loopback (config/dds/loopback.xml, set by support/test_main.cpp).
set(_domain 10)
# LOCK: a ctest resource lock for tests that share something global (the simulator's
# /clock, the GigE Vision camera address 127.0.0.1).
# TIMEOUT: seconds, for executables whose cases run whole SIL missions (one case may run
# two); it replaces test.sh's default of 300 s, which a loaded machine
# (tools/stress_test.sh) can exceed with a four-minute case. A sanitizer build
# (tools/test.sh --sanitize) scales it by DOCKLINE_TEST_TIMEOUT_SCALE.
set(DOCKLINE_TEST_TIMEOUT_SCALE 1 CACHE STRING "factor for the TIMEOUT of the SIL mission tests")
function(dockline_test name)
  cmake_parse_arguments(ARG "" "LOCK;TIMEOUT" "" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE dockline_test_main)
  add_dependencies(${name} dockline test_components)
  math(EXPR _d "${_domain} + 1")
  set(_domain ${_d} PARENT_SCOPE)
  # (one variable only: catch_discover_tests splits lists; test_main sets the rest)
  set(_props ENVIRONMENT "ROS_DOMAIN_ID=${_d}")
  if(ARG_LOCK)
    list(APPEND _props RESOURCE_LOCK ${ARG_LOCK})
  endif()
  if(ARG_TIMEOUT)
    math(EXPR _t "${ARG_TIMEOUT} * ${DOCKLINE_TEST_TIMEOUT_SCALE}")
    list(APPEND _props TIMEOUT ${_t})
  endif()
  # -w NoTests: a case whose name the filter does not match (a ';' in it splits the CMake
  # list) fails instead of passing with nothing run.
  catch_discover_tests(${name} PROPERTIES ${_props} TEST_PREFIX "${name}:" EXTRA_ARGS -w NoTests)
endfunction()

dockline_test(unit_names_qos unit/test_names_qos.cpp)
dockline_test(unit_params unit/test_params.cpp)
dockline_test(unit_launch unit/test_launch.cpp)
dockline_test(unit_msgs_reflect unit/test_msgs_reflect.cpp)
# The ROS 2 interface package generated from the IDL (idl/ros2/dockline_msgs) is the one
# checked in (regenerate: python3 idl/gen_ros2_package.py --base-dir idl -o
# idl/ros2/dockline_msgs idl/dockline_msgs/*.idl), and decodes dockline's bytes as
# dockline does (@foxglove/rosmsg2-serialization; SKIP without tests/npm/node_modules).
file(GLOB _ros2_idl ${CMAKE_SOURCE_DIR}/idl/dockline_msgs/*.idl)
add_test(NAME ros2_package_sync
  COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/idl/gen_ros2_package.py --base-dir ${CMAKE_SOURCE_DIR}/idl
          --check ${CMAKE_SOURCE_DIR}/idl/ros2/dockline_msgs ${_ros2_idl})
add_test(NAME ros2_msgs_npm
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/npm/run_ros2_msgs.sh $<TARGET_FILE:unit_msgs_reflect>
          ${CMAKE_SOURCE_DIR}/idl/ros2/dockline_msgs/msg ${CMAKE_CURRENT_BINARY_DIR}/npm-ros2-msgs)
set_tests_properties(ros2_msgs_npm PROPERTIES SKIP_RETURN_CODE 77)
dockline_test(unit_sim unit/test_sim_world.cpp unit/test_fls_model.cpp unit/test_camera_model.cpp)
target_link_libraries(unit_sim PRIVATE dockline_sim)
dockline_test(unit_camera_detector unit/test_camera_detector.cpp)
target_link_libraries(unit_camera_detector PRIVATE dockline_camera_detector dockline_sim)
dockline_test(unit_fusion unit/test_fusion.cpp)
target_link_libraries(unit_fusion PRIVATE dockline_fusion)
dockline_test(unit_oculus unit/test_oculus.cpp)
target_link_libraries(unit_oculus PRIVATE dockline_oculus)
# Hostile input for the parsers (issue 16): launch, scenario, MCAP, Oculus.
dockline_test(unit_fuzz unit/test_fuzz.cpp)
target_link_libraries(unit_fuzz PRIVATE dockline_oculus dockline_recorder dockline_sim)
dockline_test(unit_safety unit/test_safety.cpp)
target_link_libraries(unit_safety PRIVATE dockline_safety)
dockline_test(unit_fls_detector unit/test_fls_detector.cpp)
target_link_libraries(unit_fls_detector PRIVATE dockline_sonar_detector)
dockline_test(int_pubsub integration/test_pubsub.cpp)
dockline_test(int_launch integration/test_launch_run.cpp)
dockline_test(int_runtime integration/test_runtime.cpp)
dockline_test(int_sim integration/test_sim.cpp LOCK sim_world)
# One GigE Vision camera at a time may serve on 127.0.0.1.
dockline_test(int_sim_camera integration/test_sim_camera.cpp LOCK gige_camera)
target_link_libraries(int_sim_camera PRIVATE dockline_sim)  # a direct render to compare with
dockline_test(int_camera_driver integration/test_camera_driver.cpp LOCK gige_camera)
target_link_libraries(int_camera_driver PRIVATE dockline_camera_driver_lib)
dockline_test(int_perception_sil integration/test_perception_sil.cpp LOCK gige_camera)
dockline_test(int_eval integration/test_eval.cpp TIMEOUT 600)
# The Oculus backend over TCP (each case on its own port of 127.0.0.1).
dockline_test(int_oculus integration/test_oculus_sonar.cpp)
target_link_libraries(int_oculus PRIVATE dockline_oculus opencv_imgcodecs opencv_imgproc)

# Newer components: one block each, edited only by that component's author.
# --- em_locator ---
dockline_test(unit_em_locator unit/test_em_locator.cpp)
target_link_libraries(unit_em_locator PRIVATE dockline_em_locator dockline_sim)
# --- winch_controller ---
dockline_test(unit_winch unit/test_winch_controller.cpp)
target_link_libraries(unit_winch PRIVATE dockline_winch_controller dockline_sim)
find_package(ZLIB REQUIRED)  # the test recomputes CRCs
dockline_test(unit_dock_link unit/test_dock_link.cpp)
target_link_libraries(unit_dock_link PRIVATE dockline_dock_link ZLIB::ZLIB)
dockline_test(int_winch_sil integration/test_winch_sil.cpp LOCK dock_link)  # one firmware per domain: its UDP port
target_link_libraries(int_winch_sil PRIVATE dockline_dock_udp)  # the test's link proxy
add_subdirectory(foreign)
# --- recorder ---
dockline_test(unit_mcap unit/test_mcap.cpp)
target_link_libraries(unit_mcap PRIVATE dockline_recorder yaml-cpp)
# The same recording as every variant @mcap/core's writer can produce (1152 files), read
# by dockline's reader; SKIP without tests/npm/node_modules.
add_test(NAME unit_mcap_npm_variants
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/npm/run_variants.sh $<TARGET_FILE:unit_mcap> ${CMAKE_CURRENT_BINARY_DIR}/npm-variants)
set_tests_properties(unit_mcap_npm_variants PROPERTIES SKIP_RETURN_CODE 77)
dockline_test(int_record integration/test_record.cpp)
target_link_libraries(int_record PRIVATE dockline_recorder foreign_types)
# The npm MCAP tools (@mcap/core, @foxglove/omgidl-serialization) read a recording of
# real DDS traffic; without tests/npm/node_modules (tools/setup_npm.sh) it reports SKIP.
math(EXPR _npm_domain "${_domain} + 1")
set(_domain ${_npm_domain})
add_test(NAME int_record_npm
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/npm/run_check.sh $<TARGET_FILE:int_record> ${CMAKE_CURRENT_BINARY_DIR}/npm-check)
set_tests_properties(int_record_npm PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT "ROS_DOMAIN_ID=${_npm_domain}")
# --- DDS Security ---
dockline_test(int_security integration/test_security.cpp)
# --- Foxglove ---
dockline_test(unit_foxglove unit/test_foxglove.cpp)
target_link_libraries(unit_foxglove PRIVATE dockline_foxglove dockline_introspection dockline_recorder)
dockline_test(int_foxglove integration/test_foxglove.cpp)
target_link_libraries(int_foxglove PRIVATE dockline_foxglove dockline_introspection dockline_recorder)
# A SIL through the bridge to Foxglove's own WebSocket client, and its --foxglove
# recording through Foxglove's libraries; SKIP without tests/npm/node_modules.
math(EXPR _fox_domain "${_domain} + 1")
set(_domain ${_fox_domain})
add_test(NAME int_foxglove_npm
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/npm/run_foxglove.sh $<TARGET_FILE:int_foxglove> ${CMAKE_CURRENT_BINARY_DIR}/npm-foxglove)
set_tests_properties(int_foxglove_npm PROPERTIES SKIP_RETURN_CODE 77 RESOURCE_LOCK gige_camera TIMEOUT 600
  ENVIRONMENT "ROS_DOMAIN_ID=${_fox_domain}")
# --- introspection ---
dockline_test(unit_dynamic_cdr unit/test_dynamic_cdr.cpp)
# foreign_types: the TypeObjects idlc generated, read back without DDS traffic
target_link_libraries(unit_dynamic_cdr PRIVATE dockline_introspection foreign_types)
dockline_test(int_type_echo integration/test_type_echo.cpp)
add_dependencies(int_type_echo foreign_talker)
target_compile_definitions(int_type_echo PRIVATE FOREIGN_TALKER="$<TARGET_FILE:foreign_talker>")
# --- guidance / mission ---
dockline_test(unit_guidance unit/test_guidance.cpp)
target_link_libraries(unit_guidance PRIVATE dockline_guidance)
dockline_test(int_mission integration/test_mission.cpp LOCK gige_camera TIMEOUT 900)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
target_include_directories(int_mission SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(int_mission PRIVATE ${OpenCV_LIBS} yaml-cpp)
# Campaign dry runs and merges: nothing is launched, so no lock.
dockline_test(int_montecarlo integration/test_montecarlo.cpp)
target_include_directories(int_montecarlo SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(int_montecarlo PRIVATE ${OpenCV_LIBS})
# --- plot ---
dockline_test(int_plot integration/test_plot.cpp)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)  # the test decodes the PNGs
target_include_directories(int_plot SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(int_plot PRIVATE dockline_recorder opencv_core opencv_imgproc opencv_imgcodecs)
# --- exceptions from component code ---
dockline_test(int_exceptions integration/test_exceptions.cpp)
if(TARGET sonar_detector)  # the CLI test runs the product's sonar detector
  add_dependencies(int_exceptions sonar_detector)
endif()

# --- COLA2 bridge (components/cola2_bridge): the conversions always, the ROS 1 side only
# where Debian's roscpp is installed ---
dockline_test(unit_cola2_bridge ros1/test_cola2_convert.cpp)
target_link_libraries(unit_cola2_bridge PRIVATE dockline_cola2_convert)
get_property(_have_ros1 GLOBAL PROPERTY DOCKLINE_HAVE_ROS1)
if(_have_ros1)
  find_program(DOCKLINE_ROSMASTER rosmaster PATHS /usr/bin NO_DEFAULT_PATH)
  add_subdirectory(ros1)
  dockline_test(unit_cola2_msgs ros1/test_cola2_msgs.cpp)
  target_link_libraries(unit_cola2_msgs PRIVATE dockline_cola2_msgs)
  set_target_properties(unit_cola2_msgs PROPERTIES CXX_STANDARD 17)  # Debian's ROS 1 headers predate C++20
  if(DOCKLINE_ROSMASTER)
    dockline_test(int_cola2_bridge integration/test_cola2_bridge.cpp)
    add_dependencies(int_cola2_bridge cola2_stub cola2_bridge)
    target_compile_definitions(int_cola2_bridge PRIVATE COLA2_STUB="$<TARGET_FILE:cola2_stub>"
                               ROSMASTER="${DOCKLINE_ROSMASTER}")
  else()
    message(STATUS "tests: int_cola2_bridge skipped, no rosmaster (apt-get install python3-rosmaster)")
  endif()
else()
  message(STATUS "tests: unit_cola2_msgs and int_cola2_bridge skipped (no ROS 1)")
endif()

# The floors (ARCHITECTURE §9): no DDS outside core, the recorder's DDS part, introspection
# and *_component glue; nothing of the simulator in a vehicle or dock component.
add_test(NAME layout COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layout.py ${CMAKE_SOURCE_DIR})
# docker/compose.yaml's topology and the per-host Cyclone configurations tools/compose.py
# makes of it (the containers themselves run in tools/systest.sh).
add_test(NAME compose_config COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/systest/check_compose.py ${CMAKE_SOURCE_DIR})
# Every component README's parameter table is its schema (`dockline component params TYPE`).
add_test(NAME readme_params COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/readme/check_params.py
  $<TARGET_FILE:dockline> ${CMAKE_SOURCE_DIR})
