# drivers/balancer: CAN endpoints (socketcan:, unix:) and the CANopen balancer node logic.
file(GLOB balancer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_balancer SOURCES ${balancer_sources}
  PUBLIC fastrack_protocol fastrack_session fastrack_config Boost::boost
         Threads::Threads)
