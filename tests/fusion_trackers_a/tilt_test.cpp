// Tilt correction (4-23..4-26).
#include <fastrack/core/units.hpp>
#include <fastrack/fusion/trackers/tracker_imu_mag_tilt.hpp>

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace fastrack::fusion {
namespace {

Eigen::Quaterniond random_q(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

TEST(TiltCorrection, LeavesACorrectTiltAlone) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Quaterniond q = random_q(rng);
    const Eigen::Vector3d f = q.conjugate() * Eigen::Vector3d(0, 0, 9.8);
    EXPECT_LT(correct_tilt(q, f).angularDistance(q), 1e-9);
  }
}

TEST(TiltCorrection, FixesTheTiltAndKeepsTheHeadingClose) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond truth = random_q(rng);
    const Eigen::Vector3d f = truth.conjugate() * Eigen::Vector3d(0, 0, 9.8);
    // A tilt error of up to ~8° about a horizontal axis.
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), 0).normalized();
    const Eigen::Quaterniond est =
        Eigen::Quaterniond(Eigen::AngleAxisd(8 * kRadPerDeg * std::abs(n(rng)) / 2, axis)) * truth;
    const Eigen::Quaterniond fixed = correct_tilt(est, f);
    // The third row of C now matches the measured vertical (4-19..4-21).
    const Eigen::Vector3d up = fixed * f.normalized();
    EXPECT_LT((up - Eigen::Vector3d::UnitZ()).norm(), 1e-9) << i;
    EXPECT_NEAR(fixed.norm(), 1.0, 1e-12);
    // Holding one component keeps the change small: close to the truth (heading not lost).
    EXPECT_LT(fixed.angularDistance(truth), 20 * kRadPerDeg) << i;
  }
}

} // namespace
} // namespace fastrack::fusion
