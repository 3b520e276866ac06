# drivers/protocol: pure codecs (3DM-GX2, CAN frames, candump lines, CANopen balancer).
# No I/O: everything here is driven by bytes and times handed in.
file(GLOB protocol_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_protocol SOURCES ${protocol_sources} PUBLIC fastrack_core)
