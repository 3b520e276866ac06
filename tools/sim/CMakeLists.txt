# tools/sim: the session simulator behind `fastrack simulate` — operator model,
# rigid-body kinematics, sensor models and the session writer.
file(GLOB sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_sim SOURCES ${sim_sources}
  PUBLIC fastrack_config fastrack_session fastrack_protocol fastrack_fusion Eigen3::Eigen
  PRIVATE tomlplusplus::tomlplusplus)
set_property(GLOBAL APPEND PROPERTY FASTRACK_TOOL_LIBS fastrack_sim)
