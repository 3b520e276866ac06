# drivers/gx2: the 3DM-GX2 host driver over a serial port (Boost.Asio), wire.md §1.
file(GLOB gx2_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_gx2 SOURCES ${gx2_sources}
  PUBLIC fastrack_protocol fastrack_config Boost::boost Threads::Threads)
