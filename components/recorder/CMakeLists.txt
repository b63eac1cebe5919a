# MCAP recording and replay: the MCAP writer/reader (no DDS), the raw-CDR DDS plumbing
# and the recording session (dockline_recorder), and the recorder::Recorder component.
find_package(PkgConfig REQUIRED)
pkg_check_modules(DOCKLINE_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(DOCKLINE_LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)  # crc32 (the IEEE CRC that MCAP uses)

add_library(dockline_recorder STATIC
  src/mcap_writer.cpp
  src/mcap_reader.cpp
  src/raw_cdr.cpp
  src/recorder.cpp)
target_include_directories(dockline_recorder PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dockline_recorder
  PUBLIC dockline_core
  PRIVATE PkgConfig::DOCKLINE_ZSTD PkgConfig::DOCKLINE_LZ4 ZLIB::ZLIB)

dockline_add_component(recorder SOURCES src/recorder_component.cpp LIBS dockline_recorder)
