# End-to-end tests: the whole station as separate processes over real transports —
# fastrack simulate -> fastrack vcan (unix: CAN bus) + fastrack replay (virtual 3DM-GX2 on
# a pty, CAN frames, virtual tool controller on loopback Modbus/TCP) -> stationd.
# Their names start with E2e (ctest -R E2e).
if(TARGET stationd AND TARGET fastrack)
  fastrack_test(e2e_tests UNITY SOURCES station_stack.cpp json_lines.cpp operator_errors_test.cpp
    sensor_fault_test.cpp tool_down_test.cpp restart_test.cpp under_load_test.cpp teach_test.cpp
    LIBS fastrack_test_support fastrack_replay fastrack_journal fastrack_session fastrack_config
         SQLite::SQLite3
    # One whole station at a time: each runs in real time with its own timing limits
    # (100 ms to disable), and two stacks plus the unit tests beside them on 2 cores would
    # measure the machine rather than the station.
    # They are the suite's critical path (~40 s each, one at a time): a high COST makes
    # ctest start them first, on a clean tree too, and fill the other core with the rest.
    PROPERTIES RESOURCE_LOCK fastrack_station_stack COST 1000)
  target_compile_definitions(e2e_tests PRIVATE
    E2E_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios")
  add_dependencies(e2e_tests fastrack stationd)
endif()
