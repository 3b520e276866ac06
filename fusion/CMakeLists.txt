# fusion/: estimation, pure and deterministic. Eigen only: no I/O, clocks, threads.
file(GLOB_RECURSE fusion_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_fusion SOURCES ${fusion_sources} PUBLIC fastrack_core Eigen3::Eigen)
