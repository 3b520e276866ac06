// The start-up rest (Rules 6-1..6-3): every tracker's gyro bias and first tilt.
#include <fastrack/fusion/calibration/initial_rest.hpp>

#include <gtest/gtest.h>

#include <random>

namespace fastrack::fusion {
namespace {

constexpr TimeNs kStep = 10'000'000; // 100 Hz
const Eigen::Vector3d kBias(0.01, -0.02, 0.005);
const Eigen::Vector3d kGravity(0.3, -0.2, 9.79);

struct Noisy {
  std::mt19937_64 rng{1};
  std::normal_distribution<double> n{0.0, 0.002};
  Eigen::Vector3d operator()(const Eigen::Vector3d& v) {
    return v + Eigen::Vector3d(n(rng), n(rng), n(rng));
  }
};

TEST(InitialRest, TheFirstSecondGivesTheBiasAndTheTiltThenTheRateIsCorrected) {
  InitialRestEstimator rest; // Rule 6-1: 1 s
  Noisy noisy;
  TimeNs t = 0;
  for (int i = 0; i < 100; ++i, t += kStep) {
    EXPECT_TRUE(rest.update(t, noisy(kBias), noisy(kGravity))); // ω = 0 meanwhile
    EXPECT_FALSE(rest.done());
  }
  const Eigen::Vector3d turning(0.5, 0.0, -0.25);
  EXPECT_FALSE(rest.update(t, kBias + turning, kGravity));
  ASSERT_TRUE(rest.done());
  EXPECT_LT((rest.bias() - kBias).norm(), 0.001);                       // Rule 6-2
  EXPECT_LT((rest.corrected(kBias + turning) - turning).norm(), 0.001); // Rule 6-3
  EXPECT_LT((rest.mean_force() - kGravity).norm(), 0.001);              // the first tilt
  // Over: later samples change nothing.
  EXPECT_FALSE(rest.update(t + kStep, Eigen::Vector3d(1, 1, 1), Eigen::Vector3d::Zero()));
  EXPECT_LT((rest.bias() - kBias).norm(), 0.001);
}

TEST(InitialRest, AnExtendedRestGoesOnUntilTheToolMovesAndAveragesItAll) {
  InitialRestEstimator rest(InitialRestParams{1.0, true});
  TimeNs t = 0;
  // 3 s of rest: longer than duration_s, and still resting.
  for (int i = 0; i < 300; ++i, t += kStep) {
    const double slow = (i < 150 ? -1.0 : 1.0) * 0.001; // a bias seen better over 3 s
    ASSERT_TRUE(rest.update(t, kBias + Eigen::Vector3d(slow, 0, 0), kGravity));
  }
  EXPECT_FALSE(rest.done());
  // Motion reported: over, with the mean of all 3 s.
  EXPECT_FALSE(rest.update(t, Eigen::Vector3d(0.4, 0, 0), kGravity, false, true));
  EXPECT_TRUE(rest.done());
  EXPECT_LT((rest.bias() - kBias).norm(), 1e-9);
  EXPECT_EQ(rest.state().samples, 300);
}

TEST(InitialRest, MotionBeforeDurationDoesNotCutTheRuleSecondShort) {
  InitialRestEstimator rest(InitialRestParams{1.0, true});
  TimeNs t = 0;
  for (int i = 0; i < 50; ++i, t += kStep) {
    EXPECT_TRUE(rest.update(t, kBias, kGravity, false, true)); // Rule 6-1 holds 1 s
  }
  EXPECT_FALSE(rest.done());
}

TEST(InitialRest, DisturbedSamplesStayOutOfTheMeans) {
  InitialRestEstimator rest;
  TimeNs t = 0;
  for (int i = 0; i < 100; ++i, t += kStep) {
    const bool knock = i >= 40 && i < 45; // a knock on the case and its ringing
    const Eigen::Vector3d rate = knock ? Eigen::Vector3d(3.0, -2.0, 1.0) : kBias;
    const Eigen::Vector3d force = knock ? Eigen::Vector3d(40.0, 0, 0) : kGravity;
    EXPECT_TRUE(rest.update(t, rate, force, knock));
  }
  EXPECT_FALSE(rest.update(t, kBias, kGravity));
  EXPECT_LT((rest.bias() - kBias).norm(), 1e-12);
  EXPECT_LT((rest.mean_force() - kGravity).norm(), 1e-12);
  EXPECT_EQ(rest.state().samples, 95);
}

TEST(InitialRest, StateRestoresTheEstimator) {
  InitialRestEstimator a;
  TimeNs t = 0;
  for (int i = 0; i < 60; ++i, t += kStep) {
    a.update(t, kBias, kGravity);
  }
  InitialRestEstimator b;
  b.set_state(a.state());
  for (int i = 0; i < 41; ++i, t += kStep) {
    EXPECT_EQ(a.update(t, kBias, kGravity), b.update(t, kBias, kGravity));
  }
  EXPECT_TRUE(b.done());
  EXPECT_EQ(a.bias(), b.bias());
}

} // namespace
} // namespace fastrack::fusion
