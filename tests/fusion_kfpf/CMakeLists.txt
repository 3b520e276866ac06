fastrack_test(fusion_kfpf_tests
  SOURCES quaternion_test.cpp kfpf_test.cpp kfpf_refiner_test.cpp bolt_identification_test.cpp
          balancer_drift_test.cpp heading_consistency_test.cpp kfpf_heading_test.cpp
          kfpf_options_test.cpp kfpf_restart_test.cpp attitude_from_motion_test.cpp
  LIBS fastrack_fusion)
# Its own executable: it replaces the global operator new to count allocations.
fastrack_test(fusion_kfpf_allocation_test UNITY
  SOURCES kfpf_allocation_test.cpp ${FASTRACK_COUNTING_ALLOCATOR}
  LIBS fastrack_fusion fastrack_test_support)
