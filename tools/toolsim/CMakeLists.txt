# tools/toolsim: a Modbus server that behaves as a tightening-tool controller on the
# generic map (wire.md §3), for tests, demos and replays (`fastrack toolsim`).
file(GLOB toolsim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_toolsim SOURCES ${toolsim_sources} PUBLIC fastrack_toolctl)
set_property(GLOBAL APPEND PROPERTY FASTRACK_TOOL_LIBS fastrack_toolsim)
