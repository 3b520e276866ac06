# drivers/session: the session folder's files (imu.log, can.log, truth.csv), streamed.
file(GLOB session_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_session SOURCES ${session_sources}
  PUBLIC fastrack_protocol fastrack_config
  PRIVATE nlohmann_json::nlohmann_json)
