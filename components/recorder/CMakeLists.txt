# MCAP recording and replay: the MCAP writer/reader (no DDS), the raw-CDR DDS plumbing
# and the recording session (dockline_recorder), and the recorder::Recorder component.
find_package(PkgConfig REQUIRED)
pkg_check_modules(DOCKLINE_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(DOCKLINE_LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)  # crc32 (the IEEE CRC that MCAP uses)

# The MCAP format alone (no DDS): writer and reader.
add_library(dockline_mcap STATIC src/mcap_writer.cpp src/mcap_reader.cpp src/mcap_bag.cpp)
target_include_directories(dockline_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dockline_mcap PUBLIC dockline_base
  PRIVATE PkgConfig::DOCKLINE_ZSTD PkgConfig::DOCKLINE_LZ4 ZLIB::ZLIB)
# The DDS side: raw-CDR plumbing and the recording session.
add_library(dockline_recorder STATIC src/raw_cdr.cpp src/recorder.cpp)
target_link_libraries(dockline_recorder PUBLIC dockline_mcap dockline_core dockline_foxglove)

dockline_add_component(recorder SOURCES src/recorder_component.cpp LIBS dockline_recorder)
