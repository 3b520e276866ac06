fastrack_test(fusion_calibration_test UNITY
  SOURCES six_pose_test.cpp nine_param_test.cpp pose_finder_test.cpp gyro_calibration_test.cpp
          initial_rest_test.cpp pivot_calibration_test.cpp pivot_refinement_test.cpp
          imu_correction_test.cpp
  LIBS fastrack_fusion)
# The calibrate tool: the guide and the session calibration (imu.log -> report -> station file).
fastrack_test(fusion_calibration_tool_test
  SOURCES calibrate_tool_test.cpp
  LIBS fastrack_calibrate fastrack_session fastrack_protocol fastrack_config)
# Unity build (FASTRACK_TEST_UNITY): nine_param_test.cpp defines random_direction and kG as
# six_pose_test.cpp and pose_finder_test.cpp do, so it compiles on its own.
set_source_files_properties(nine_param_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
