fastrack_test(evaluate_broad_tests
  SOURCES broad_regression_test.cpp
  LIBS fastrack_evaluate)
