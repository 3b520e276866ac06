// The heading check on synthetic horizontal motion: it measures the angle between the
// balancer's and the tracked acceleration, and noise costs coherence, not bias.
#include <fastrack/core/units.hpp>
#include <fastrack/fusion/trackers/kfpf/heading_consistency.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace fastrack::fusion {
namespace {

struct Motion {
  double amplitude_m = 0.1;   ///< per horizontal axis
  double frequency_hz = 0.8;  ///< of the hand's sway
  double vibration_rms = 0.0; ///< white noise on the acceleration, m/s² per axis
  double tone_ms2 = 0.0;      ///< a motor tone on the acceleration, m/s²
  double position_noise_m = 0.002;
  double imu_rate_hz = 100.0;
};

/// Runs `seconds` of motion through the check, the tracked acceleration turned by
/// `heading_error` about the vertical.
HeadingConsistencyState run(const HeadingConsistency& check, const Motion& m, double heading_error,
                            double seconds_total, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  HeadingConsistencyState s;
  const double w = 2.0 * std::numbers::pi * m.frequency_hz;
  const auto position = [&](double t) {
    return Eigen::Vector3d(m.amplitude_m * std::sin(w * t),
                           m.amplitude_m * std::sin(0.7 * w * t + 1.0),
                           0.02 * std::sin(1.3 * w * t));
  };
  const auto acceleration = [&](double t) {
    return Eigen::Vector3d(-w * w * m.amplitude_m * std::sin(w * t),
                           -0.49 * w * w * m.amplitude_m * std::sin(0.7 * w * t + 1.0),
                           -1.69 * w * w * 0.02 * std::sin(1.3 * w * t));
  };
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(-heading_error, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double imu_dt = 1.0 / m.imu_rate_hz;
  double next_position = 0.0;
  for (double t = 0.0; t < seconds_total; t += imu_dt) {
    Eigen::Vector3d a = acceleration(t - 0.5 * imu_dt);
    a += m.vibration_rms * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    a.x() += m.tone_ms2 * std::sin(2.0 * std::numbers::pi * 43.0 * t);
    check.add_acceleration(s, turn * a, from_seconds(t), imu_dt);
    while (next_position <= t + 1e-9) {
      const Eigen::Vector3d noise =
          m.position_noise_m * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
      check.add_position(s, position(next_position) + noise, from_seconds(next_position));
      next_position += 0.01;
    }
  }
  return s;
}

TEST(HeadingConsistency, MeasuresTheHeadingErrorOfTheTrackedAcceleration) {
  const HeadingConsistency check;
  for (const double deg : {0.0, 10.0, 45.0, 90.0, 135.0, 180.0, -75.0, -120.0}) {
    const auto s = run(check, Motion{}, deg * kRadPerDeg, 20.0);
    ASSERT_TRUE(check.judged(s)) << deg;
    const double error =
        std::remainder(check.heading_error(s) - deg * kRadPerDeg, 2.0 * std::numbers::pi);
    EXPECT_LT(std::abs(error), 2.0 * kRadPerDeg) << deg;
    EXPECT_GT(check.coherence(s), 0.95) << deg;
    EXPECT_EQ(check.contradicted(s), std::abs(deg) > 57.3) << deg; // none within its 3σ of 57°
  }
}

TEST(HeadingConsistency, VibrationLowersCoherenceButDoesNotTurnTheEstimate) {
  const HeadingConsistency check;
  // A motor running in the air (7 m/s² broadband, issue 11) and a 43 Hz tone at
  // 100 Hz sampling: zero-mean, so the double integration averages them out.
  Motion vibrating;
  vibrating.vibration_rms = 7.0;
  vibrating.tone_ms2 = 10.0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto right = run(check, vibrating, 0.0, 20.0, seed);
    ASSERT_TRUE(check.judged(right));
    EXPECT_LT(std::abs(check.heading_error(right)), 10.0 * kRadPerDeg) << seed;
    EXPECT_FALSE(check.contradicted(right)) << seed;
    const auto wrong = run(check, vibrating, 120.0 * kRadPerDeg, 20.0, seed);
    EXPECT_TRUE(check.contradicted(wrong)) << seed;
  }
}

TEST(HeadingConsistency, JudgesNothingWithoutHorizontalAcceleration) {
  const HeadingConsistency check;
  // Held still, vibrating: the heading is not observable, whatever it is.
  Motion still;
  still.amplitude_m = 0.0;
  still.vibration_rms = 3.0;
  const auto s = run(check, still, 150.0 * kRadPerDeg, 20.0);
  EXPECT_FALSE(check.judged(s));
  EXPECT_FALSE(check.contradicted(s));
}

TEST(HeadingConsistency, AGapInTheReadingsStartsTheBlocksAgain) {
  const HeadingConsistency check;
  HeadingConsistencyState s;
  const Eigen::Vector3d a(1.0, 0.0, 0.0);
  // Constant acceleration along x, readings every 10 ms for 1 s...
  const auto x = [](double t) { return 0.5 * t * t; };
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k;
    if (k > 0) {
      check.add_acceleration(s, a, from_seconds(t), 0.01);
    }
    check.add_position(s, Eigen::Vector3d(x(t), 0.0, 0.0), from_seconds(t));
  }
  const double pairs = s.weight;
  EXPECT_GT(pairs, 2.0);
  // ...then the marker is lost for a second: the block across the gap is dropped,
  // not compared with the force over it.
  check.add_position(s, Eigen::Vector3d(x(2.0) + 0.3, 0.0, 0.0), from_seconds(2.0));
  EXPECT_FALSE(s.blocks.have_previous);
  EXPECT_NEAR(s.weight, pairs, 1e-12);
  EXPECT_LT(std::abs(check.heading_error(s)), 1e-6);
}

} // namespace
} // namespace fastrack::fusion
