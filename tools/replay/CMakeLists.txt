# tools/replay: `fastrack replay` (a session played back as a virtual 3DM-GX2 on a
# pseudo-terminal and as CAN frames on a bus) and `fastrack vcan` (a unix: CAN bus).
file(GLOB replay_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_replay SOURCES ${replay_sources}
  PUBLIC fastrack_balancer fastrack_session fastrack_protocol fastrack_config fastrack_toolsim Boost::boost
         Threads::Threads
  PRIVATE fastrack_sim)  # scenario.toml: the results of a simulated session's attempts
set_property(GLOBAL APPEND PROPERTY FASTRACK_TOOL_LIBS fastrack_replay)
