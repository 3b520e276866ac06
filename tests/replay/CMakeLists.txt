fastrack_test(replay_tests SOURCES replay_test.cpp LIBS fastrack_replay fastrack_gx2)
target_include_directories(replay_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(replay_tests fastrack)  # runs `fastrack replay` and `fastrack vcan`
