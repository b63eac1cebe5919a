# The dock's winch controller: the pure control library (no DDS) and its component.
add_library(dockline_winch_controller STATIC src/winch_controller.cpp src/heave_estimator.cpp)
target_include_directories(dockline_winch_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_target_properties(dockline_winch_controller PROPERTIES POSITION_INDEPENDENT_CODE ON)
dockline_add_component(winch_controller SOURCES src/winch_controller_component.cpp LIBS dockline_winch_controller)
