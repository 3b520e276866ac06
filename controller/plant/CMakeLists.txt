# controller/plant: the journal's outbox to the plant's MQTT broker (libmosquitto), on a
# thread of its own.
find_package(nlohmann_json 3 REQUIRED)
file(GLOB plant_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_plant SOURCES ${plant_sources}
  PUBLIC fastrack_journal fastrack_config
  PRIVATE PkgConfig::MOSQUITTO Threads::Threads nlohmann_json::nlohmann_json fastrack_realtime)
