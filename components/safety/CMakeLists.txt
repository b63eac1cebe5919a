# The vehicle's safety supervisor: its rules as a pure library (no DDS; unit_safety tests
# it) and the component that feeds it and acts on its level.
add_library(dockline_safety STATIC src/supervisor.cpp)
target_include_directories(dockline_safety PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dockline_safety PUBLIC dockline_base)
dockline_add_component(safety SOURCES src/safety_component.cpp LIBS dockline_safety)
