# drivers/toolctl: the tightening-tool controller's Modbus client (libmodbus),
# one file per transport (tcp://, rtu:) behind one core (style.md, libmodbus-like).
file(GLOB toolctl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_toolctl SOURCES ${toolctl_sources}
  PUBLIC fastrack_config fastrack_protocol PkgConfig::MODBUS Threads::Threads)
