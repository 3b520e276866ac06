# controller/hmi: the operator's web screen (HTTP + WebSocket with Boost.Beast) on its
# own thread, the supervisor's access (PBKDF2 PIN hash from OpenSSL's libcrypto), and
# the state snapshot as JSON (nlohmann-json). The page itself is plain files in web/,
# copied next to the programs (share/fastrack/hmi) and installed with them.
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED)
file(GLOB hmi_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
fastrack_library(fastrack_hmi SOURCES ${hmi_sources}
  PUBLIC fastrack_config fastrack_interlock Boost::boost Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json OpenSSL::Crypto fastrack_realtime)

file(GLOB hmi_web_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/*)
set(FASTRACK_HMI_WEB_BUILD_DIR ${CMAKE_BINARY_DIR}/share/fastrack/hmi CACHE INTERNAL "")
add_custom_target(fastrack_hmi_web ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FASTRACK_HMI_WEB_BUILD_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${hmi_web_files} ${FASTRACK_HMI_WEB_BUILD_DIR}
  DEPENDS ${hmi_web_files}
  COMMENT "HMI page -> share/fastrack/hmi")
add_dependencies(fastrack_hmi fastrack_hmi_web)
install(FILES ${hmi_web_files} DESTINATION share/fastrack/hmi)
