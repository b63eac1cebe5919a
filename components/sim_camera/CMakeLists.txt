find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
dockline_add_component(sim_camera SOURCES src/sim_camera_component.cpp LIBS dockline_sim PkgConfig::ARAVIS)
