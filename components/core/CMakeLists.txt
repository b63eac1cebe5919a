add_library(dockline_core SHARED
  src/names.cpp
  src/qos.cpp
  src/clock.cpp
  src/runtime.cpp
  src/executor.cpp
  src/pubsub.cpp
  src/lockstep.cpp
  src/log.cpp
  src/component.cpp
  src/generic.cpp
  src/security.cpp
)
target_include_directories(dockline_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dockline_core PUBLIC dockline_base dockline_msgs CycloneDDS::ddsc yaml-cpp spdlog::spdlog
  Threads::Threads ${CMAKE_DL_LIBS})
