# A plain Cyclone C program with its own types, foreign to dockline: the peer for
# tests/integration/test_type_echo.cpp.
get_property(_langs GLOBAL PROPERTY ENABLED_LANGUAGES)
if(NOT "C" IN_LIST _langs)
  enable_language(C)
endif()
idlc_generate(TARGET foreign_types FILES ${CMAKE_CURRENT_SOURCE_DIR}/foreign_types.idl)
add_executable(foreign_talker foreign_talker.c)
target_link_libraries(foreign_talker PRIVATE foreign_types CycloneDDS::ddsc)
