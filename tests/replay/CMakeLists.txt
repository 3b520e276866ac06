fastrack_test(replay_tests UNITY SOURCES replay_test.cpp replay_tool_test.cpp
  LIBS fastrack_replay fastrack_gx2 fastrack_fusion fastrack_test_support)
target_include_directories(replay_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(replay_tests fastrack)  # runs `fastrack replay` and `fastrack vcan`

# GCC 12 warns "may be used uninitialized" inside libstdc++'s own <regex> at
# some optimisation levels (a false positive); this test parses output with std::regex.
target_compile_options(replay_tests PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
