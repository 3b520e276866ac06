# The operator's screen: access control and PIN hashing, the HMI server over loopback
# sockets, and the page itself in headless Chromium against a replayed station.
if(TARGET fastrack_hmi)
  find_package(nlohmann_json 3 REQUIRED)
  fastrack_test(hmi_test UNITY SOURCES access_test.cpp cycle_board_test.cpp hmi_server_test.cpp
    LIBS fastrack_hmi fastrack_test_support nlohmann_json::nlohmann_json)
  # stationd with its page: a resume with NOKs in the journal; a part id to MID 0050.
  if(TARGET stationd AND TARGET fastrack)
    fastrack_test(hmi_stationd_test SOURCES hmi_stationd_test.cpp
      LIBS fastrack_hmi fastrack_journal fastrack_config fastrack_test_support
           nlohmann_json::nlohmann_json)
    add_dependencies(hmi_stationd_test stationd fastrack)
  endif()
endif()

# One real-browser test (~60-80 s): Debian's /usr/bin/chromium over DevTools with
# puppeteer-core (tests/hmi/package.json, package-lock.json; tools/install-deps runs
# `npm ci` here), the whole stack as processes (simulate, vcan, replay, stationd).
# Screenshots of each step: build tree, tests/hmi/artifacts/.
if(TARGET stationd AND TARGET fastrack)
  find_program(FASTRACK_NODE node REQUIRED)
  add_test(NAME HmiBrowser.OperatorErrorsSession
    COMMAND ${FASTRACK_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/hmi_browser_test.js
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(HmiBrowser.OperatorErrorsSession PROPERTIES
    ENVIRONMENT "FASTRACK_BIN=$<TARGET_FILE:fastrack>;STATIOND_BIN=$<TARGET_FILE:stationd>;HMI_WEB=${FASTRACK_HMI_WEB_BUILD_DIR};HMI_ARTIFACTS=${CMAKE_CURRENT_BINARY_DIR}/artifacts;HMI_SCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/scenarios/hmi_operator_errors.toml"
    TIMEOUT 240 RESOURCE_LOCK fastrack_station_stack COST 900)
endif()
