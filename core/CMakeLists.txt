# core/: the seam types between the layers (architecture.md, "Data types at the
# seams") and the host clock. Plain C++ with no Eigen, so that the drivers, the
# interlock and the parsers' fuzz targets compile without the estimation's headers.
file(GLOB core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_core SOURCES ${core_sources})
