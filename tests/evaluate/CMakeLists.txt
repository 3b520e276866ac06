fastrack_test(evaluate_broad_tests
  SOURCES broad_regression_test.cpp
  LIBS fastrack_evaluate fastrack_test_support)
fastrack_test(evaluate_simulated_tests
  SOURCES simulated_acceptance_test.cpp
  LIBS fastrack_evaluate fastrack_sim fastrack_test_support)
