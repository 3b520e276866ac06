// Appendix B gain / acceleration sensitivity (the start-up bias: initial_rest_test.cpp).
#include <fastrack/fusion/calibration/gyro_calibration.hpp>

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace fastrack::fusion {
namespace {

TEST(GyroAppendixB, SensitivityBiasAndGainFromPosesAndOneTurn) {
  // Truth of (B-1): ω_meas = GG·ω + GB + GAS·A.
  const Eigen::Vector3d gg(1.05, 0.97, 1.02);
  const Eigen::Vector3d gb(0.02, -0.01, 0.004);
  const Eigen::Vector3d gas(0.001, -0.002, 0.0015);
  auto measure = [&](const Eigen::Vector3d& w, const Eigen::Vector3d& a) {
    return Eigen::Vector3d(gg.cwiseProduct(w) + gb + gas.cwiseProduct(a));
  };
  // Two stationary poses: z up, then z down (x and y see about zero in both).
  const Eigen::Vector3d a1(0.3, -0.2, 9.8);
  const Eigen::Vector3d a2(-0.1, 0.4, -9.8);
  const Eigen::Vector3d sens =
      gyro_acceleration_sensitivity(a1, measure({0, 0, 0}, a1), a2, measure({0, 0, 0}, a2));
  EXPECT_NEAR(sens.z(), gas.z(), 1e-12); // (B-2)
  EXPECT_EQ(sens.x(), 0.0);              // |A1 − A2| < 1 m/s²: not determined by this pair
  const Eigen::Vector3d bias = gyro_bias_from_pose(a1, measure({0, 0, 0}, a1), sens);
  EXPECT_NEAR(bias.z(), gb.z(), 1e-12);

  // One full turn about z on the reference block, at an uneven rate (B-3..B-5).
  GyroTurnParams tp;
  tp.bias = bias;
  tp.sensitivity = sens;
  GyroTurnGain turn(tp);
  const int n = 4000;
  const double duration = 8.0;
  TimeNs t = 0;
  for (int i = 0; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    // rate ∝ sin²(πs): integrates to exactly one turn over `duration`.
    const double rate =
        2.0 * std::numbers::pi * 2.0 / duration * std::pow(std::sin(std::numbers::pi * s), 2);
    turn.update(t, measure({0, 0, rate}, a1), a1);
    t += from_seconds(duration / n);
  }
  EXPECT_NEAR(turn.gain(2), gg.z(), 1e-3);
}

} // namespace
} // namespace fastrack::fusion
