// The attitude and the gyro's bias from motion alone (attitude_from_motion.hpp):
// what a restart while the operator is moving the tool starts from.
#include "synthetic_motion.hpp"

#include <fastrack/core/units.hpp>
#include <fastrack/fusion/calibration/attitude_from_motion.hpp>
#include <fastrack/fusion/quaternion.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace fastrack::fusion {
namespace {

struct FitRun {
  AttitudeFromMotionResult fit;
  OrientationError error;
  double t_end = 0.0;
};

/// Feeds the samples from from_s on (IMU rates as read, tool frame = IMU frame)
/// until the estimator is ready, and fits.
FitRun fit_from(const test::SyntheticMotion& m, double from_s, bool with_balancer,
                unsigned seed = 7) {
  const auto samples = test::make_samples(m, from_s + 6.0, seed);
  AttitudeFromMotionParams params;
  params.gravity = m.gravity;
  const AttitudeFromMotion estimator(params);
  AttitudeFromMotionState state;
  estimator.reserve(state, m.imu_rate_hz);
  std::size_t j = 0;
  TimeNs previous = 0;
  FitRun run;
  for (const auto& s : samples.imu) {
    if (seconds(s.t) <= from_s) {
      previous = s.t;
      continue;
    }
    while (with_balancer && j < samples.positions.size() && samples.positions[j].t <= s.t) {
      const auto& p = samples.positions[j++];
      if (seconds(p.t) > from_s) {
        estimator.add_position(state, to_eigen(p.p), p.t);
      }
    }
    estimator.add_imu(state, to_eigen(s.gyro), to_eigen(s.accel), s.t, seconds(s.t - previous));
    previous = s.t;
    if (estimator.ready(state)) {
      run.t_end = seconds(s.t);
      break;
    }
  }
  run.fit = estimator.solve(state);
  run.error = orientation_error(run.fit.orientation, m.orientation(run.t_end));
  return run;
}

TEST(AttitudeFromMotion, TwoSecondsOfAHandsMotionGiveTheTiltTheHeadingAndTheBias) {
  for (const double yaw0 : {-2.6, -1.0, 0.7, 2.4}) {
    test::SyntheticMotion m;
    m.yaw0 = yaw0;
    m.gyro_bias = Eigen::Vector3d(0.009, -0.006, 0.004); // BROAD's IMU: up to 9 mrad/s
    const FitRun run = fit_from(m, m.rest_s + 3.0, true);
    EXPECT_NEAR(run.t_end - (m.rest_s + 3.0), 2.0, 0.02) << "yaw0 " << yaw0;
    EXPECT_GE(run.fit.pairs, 5) << "yaw0 " << yaw0;
    EXPECT_LT(run.error.inclination * kDegPerRad, 0.5) << "yaw0 " << yaw0;
    EXPECT_LT(run.error.heading * kDegPerRad, 3.0) << "yaw0 " << yaw0;
    // The bias: within 3σ of the truth on every axis, and better known than before
    // the fit on the axes the tilt shows.
    for (int a = 0; a < 3; ++a) {
      EXPECT_LT(std::abs(run.fit.gyro_bias[a] - m.gyro_bias[a]), 3.0 * run.fit.gyro_bias_sigma[a])
          << "yaw0 " << yaw0 << " axis " << a;
      EXPECT_LE(run.fit.gyro_bias_sigma[a], AttitudeFromMotionParams{}.gyro_bias_sigma);
    }
  }
}

TEST(AttitudeFromMotion, TheHeadingsSigmaCoversItsError) {
  // Over seeds and headings: the error is within 3σ of the fit's own covariance, so
  // the cloud drawn over ±3σ holds the truth.
  int checked = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    for (const double yaw0 : {-1.8, 0.3, 2.0}) {
      test::SyntheticMotion m;
      m.yaw0 = yaw0;
      const FitRun run = fit_from(m, m.rest_s + 2.0 + 0.3 * seed, true, seed);
      const double sigma = std::sqrt(run.fit.attitude_cov(2, 2));
      EXPECT_LT(run.error.heading, 3.0 * sigma) << "seed " << seed << " yaw0 " << yaw0;
      EXPECT_LT(sigma * kDegPerRad, 10.0) << "seed " << seed << " yaw0 " << yaw0;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 18);
}

TEST(AttitudeFromMotion, ARestingToolGivesItsTiltAndSaysItsHeadingIsUnknown) {
  // The balancer sees no acceleration: gravity alone, the tilt exact, the heading
  // not observed (its σ large, so the caller spreads the cloud over the circle).
  test::SyntheticMotion m;
  m.rest_s = 10.0;
  const FitRun run = fit_from(m, 1.0, true);
  EXPECT_LT(run.error.inclination * kDegPerRad, 0.3);
  EXPECT_GT(std::sqrt(run.fit.attitude_cov(2, 2)), std::numbers::pi / 3.0);
}

TEST(AttitudeFromMotion, WithoutTheBalancerTheMeanForceGivesTheTiltAfterThreeSeconds) {
  test::SyntheticMotion m;
  m.translation = 1.0; // gentler: its accelerations average out over the wait
  const FitRun run = fit_from(m, m.rest_s + 3.0, false);
  EXPECT_NEAR(run.t_end - (m.rest_s + 3.0), AttitudeFromMotionParams{}.force_only_after_s, 0.02);
  EXPECT_EQ(run.fit.pairs, 0);
  EXPECT_LT(run.error.inclination * kDegPerRad, 3.0);
  EXPECT_GT(run.fit.attitude_cov(2, 2), 1.0); // the heading: nothing known
}

TEST(AttitudeFromMotion, IsNotReadyBeforeItsDuration) {
  AttitudeFromMotionState state;
  const AttitudeFromMotion estimator;
  estimator.reserve(state, 100.0);
  EXPECT_FALSE(estimator.ready(state));
  for (int k = 1; k <= 150; ++k) {
    const TimeNs t = from_seconds(0.01 * k);
    estimator.add_position(state, Eigen::Vector3d(0.001 * k, 0.0, 1.0), t);
    estimator.add_imu(state, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 9.81), t, 0.01);
  }
  EXPECT_FALSE(estimator.ready(state)); // 1.5 s of 2
  for (int k = 151; k <= 200; ++k) {
    const TimeNs t = from_seconds(0.01 * k);
    estimator.add_position(state, Eigen::Vector3d(0.001 * k, 0.0, 1.0), t);
    estimator.add_imu(state, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 9.81), t, 0.01);
  }
  EXPECT_TRUE(estimator.ready(state));
}

} // namespace
} // namespace fastrack::fusion
