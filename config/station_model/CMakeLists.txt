# fastrack_station_model: what the estimators know of a station, built from
# the station file. Separate from fastrack_config so config itself needs no Eigen.
fastrack_library(fastrack_station_model
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/station_model.cpp
  PUBLIC fastrack_config fastrack_fusion)
