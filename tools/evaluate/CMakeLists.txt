# tools/evaluate: `fastrack evaluate` — a tracker run over a session as fast as the
# CPU allows, scored against truth.csv.
find_package(nlohmann_json 3 REQUIRED)
file(GLOB evaluate_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_evaluate SOURCES ${evaluate_sources}
  PUBLIC fastrack_session fastrack_config fastrack_station_model fastrack_fusion Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json)
set_property(GLOBAL APPEND PROPERTY FASTRACK_TOOL_LIBS fastrack_evaluate)
