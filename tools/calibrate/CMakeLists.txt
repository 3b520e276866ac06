# tools/calibrate: `fastrack calibrate` — accelerometer (six- and nine-parameter) and
# gyro-bias calibration from a session's stationary poses, and the guided live mode's
# pure state machine.
file(GLOB calibrate_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_calibrate SOURCES ${calibrate_sources}
  PUBLIC fastrack_session fastrack_gx2 fastrack_config fastrack_fusion Eigen3::Eigen)
set_property(GLOBAL APPEND PROPERTY FASTRACK_TOOL_LIBS fastrack_calibrate)
