# config/: the station file format and its loader (toml++).
file(GLOB config_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_config SOURCES ${config_sources} PRIVATE tomlplusplus::tomlplusplus)

# config/station_model: config::Station -> fusion::StationModel (links fusion).
add_subdirectory(station_model)
