add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(sonar_driver)
add_subdirectory(camera_driver)
