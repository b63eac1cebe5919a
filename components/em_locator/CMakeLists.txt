add_library(dockline_em_locator STATIC src/lockin.cpp src/dipole.cpp src/em_locator.cpp)
target_include_directories(dockline_em_locator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dockline_em_locator PUBLIC dockline_base Eigen3::Eigen)
dockline_add_component(em_locator SOURCES src/em_locator_component.cpp LIBS dockline_em_locator)
