# interlock/: the sequence policy as a pure state machine (no I/O, no clocks).
file(GLOB interlock_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_interlock SOURCES ${interlock_sources} PUBLIC fastrack_core fastrack_config)
