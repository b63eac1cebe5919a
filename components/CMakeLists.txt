# DOCKLINE_SKIP_COMPONENTS: folders to leave out of this build (a developer's partial
# build while a component is being written); empty for every real build.
set(DOCKLINE_SKIP_COMPONENTS "" CACHE STRING "component folders to leave out")
foreach(dir core sim sonar_driver sim_camera camera_driver camera_detector fusion sonar_detector
            em_locator winch_controller recorder introspection guidance)
  if(NOT dir IN_LIST DOCKLINE_SKIP_COMPONENTS)
    add_subdirectory(${dir})
  endif()
endforeach()
