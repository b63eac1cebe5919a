dockline_add_component(sonar_driver SOURCES src/sonar_driver_component.cpp src/sim_backend.cpp LIBS dockline_sim)
