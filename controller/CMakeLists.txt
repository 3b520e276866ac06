# controller/: stationd (the daemon) and its journal.
add_subdirectory(realtime)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/journal/CMakeLists.txt)
  add_subdirectory(journal)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/plant/CMakeLists.txt)
  add_subdirectory(plant)
endif()
add_subdirectory(hmi)

# Everything but main() is a library, so tests and the latency benchmark drive
# the same wiring stationd runs.
if(TARGET fastrack_journal AND TARGET fastrack_toolctl AND TARGET fastrack_gx2 AND TARGET fastrack_balancer)
  file(GLOB controller_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  list(REMOVE_ITEM controller_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/stationd_main.cpp)
  add_library(fastrack_controller STATIC ${controller_sources})
  target_include_directories(fastrack_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(fastrack_controller
    PUBLIC fastrack_interlock fastrack_journal fastrack_plant fastrack_toolctl fastrack_gx2 fastrack_balancer
           fastrack_session fastrack_station_model fastrack_fusion fastrack_config Boost::boost
           fastrack_hmi fastrack_teach fastrack_realtime
    PRIVATE fastrack_build_flags)
  add_executable(stationd ${CMAKE_CURRENT_SOURCE_DIR}/src/stationd_main.cpp)
  target_link_libraries(stationd PRIVATE fastrack_controller fastrack_build_flags CLI11::CLI11)
  install(TARGETS stationd DESTINATION bin)
endif()
