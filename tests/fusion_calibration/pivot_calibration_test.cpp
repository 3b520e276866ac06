// Pivot calibration on a simulated pivot: the tip in a fixed cup, the tool turned
// about it, the tracked point measured with the balancer's noise and the orientation
// with the tracker's error. The tip offset comes back within 1 mm; a turn too small
// (or about one axis only) is refused.
#include <fastrack/fusion/calibration/pivot_calibration.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace fastrack::fusion {
namespace {

constexpr double kPivotDeg = std::numbers::pi / 180.0;

struct SimulatedPivot {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Quaterniond> orientations;
};

// The tool hangs tip-down (tool z down) and is swung about the cup by up to `swing_deg`
// about the fixed x and y axes (and turned freely about its own axis), as a person does.
SimulatedPivot simulate(const Eigen::Vector3d& tip_offset, const Eigen::Vector3d& cup,
                        double swing_deg, double spin_deg, double point_noise_m,
                        double angle_noise_deg, bool one_axis, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  SimulatedPivot s;
  const Eigen::Quaterniond hanging(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  const int n = 600; // 6 s at 100 Hz
  for (int i = 0; i < n; ++i) {
    const double phase = 2.0 * std::numbers::pi * i / 200.0;
    const double ax = swing_deg * kPivotDeg * std::sin(phase);
    const double ay = one_axis ? 0.0 : swing_deg * kPivotDeg * std::cos(0.7 * phase);
    const double spin = spin_deg * kPivotDeg * std::sin(0.3 * phase);
    const Eigen::Quaterniond q = Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) * hanging *
                                 Eigen::AngleAxisd(one_axis ? 0.0 : spin, Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d p = cup - q * tip_offset;
    const Eigen::Vector3d wobble(noise(rng), noise(rng), noise(rng));
    const Eigen::Quaterniond measured =
        q * Eigen::Quaterniond(Eigen::AngleAxisd(angle_noise_deg * kPivotDeg * wobble.norm() / 1.7,
                                                 wobble.normalized()));
    s.points.push_back(p + point_noise_m * Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    s.orientations.push_back(measured);
  }
  return s;
}

TEST(PivotCalibration, RecoversTheTipOffsetWithinOneMillimetre) {
  const Eigen::Vector3d tip(0.165, 0.004, -0.021);
  const Eigen::Vector3d cup(0.31, -0.42, 0.05);
  for (unsigned seed = 1; seed <= 5; ++seed) {
    // Balancer noise 0.5 mm per axis, orientation error 0.3° (1σ), swings of ±25°.
    const auto s = simulate(tip, cup, 25.0, 40.0, 0.0005, 0.3, false, seed);
    const PivotResult r = pivot_calibration(s.points, s.orientations);
    ASSERT_EQ(r.verdict, PivotVerdict::Ok) << "condition " << r.condition;
    EXPECT_LT((r.tip_offset - tip).norm(), 0.001) << r.tip_offset.transpose();
    EXPECT_LT((r.pivot - cup).norm(), 0.001) << r.pivot.transpose();
    EXPECT_GT(r.rms_residual_m, 0.0003); // the noise shows in the residual
    EXPECT_LT(r.rms_residual_m, 0.003);
    EXPECT_GT(r.rotation_deg, 30.0);
  }
}

TEST(PivotCalibration, TrimsTheEndWhereTheTipLiftsOutOfTheCup) {
  const Eigen::Vector3d tip(0.165, 0.004, -0.021);
  const Eigen::Vector3d cup(0.31, -0.42, 0.05);
  auto s = simulate(tip, cup, 25.0, 40.0, 0.0005, 0.0, false, 7);
  const PivotResult before = pivot_calibration(s.points, s.orientations);
  // The last 30 samples: the tip rises out of the cup by up to 9 mm.
  const std::size_t n = s.points.size();
  for (std::size_t i = n - 30; i < n; ++i) {
    s.points[i].z() -= 0.0003 * static_cast<double>(i - (n - 30) + 1);
  }
  const PivotResult r = pivot_calibration(s.points, s.orientations);
  ASSERT_EQ(r.verdict, PivotVerdict::Ok);
  // The first few of them rose less than the noise (0.5 mm): they stay.
  EXPECT_GE(r.trimmed, 20);
  EXPECT_LE(r.trimmed, 30);
  EXPECT_EQ(r.first, 0);
  EXPECT_EQ(r.last, static_cast<int>(n) - r.trimmed);
  EXPECT_LT((r.tip_offset - before.tip_offset).norm(), 0.0002);
  EXPECT_LT(r.max_residual_m, 0.003);
  EXPECT_EQ(before.trimmed, 0); // nothing to trim before
}

TEST(PivotCalibration, ExactDataHasNoResidual) {
  const Eigen::Vector3d tip(0.2, 0.0, 0.01);
  const auto s = simulate(tip, Eigen::Vector3d(0, 0, 0.1), 20.0, 40.0, 0.0, 0.0, false, 3);
  const PivotResult r = pivot_calibration(s.points, s.orientations);
  ASSERT_EQ(r.verdict, PivotVerdict::Ok);
  EXPECT_LT((r.tip_offset - tip).norm(), 1e-9);
  EXPECT_LT(r.rms_residual_m, 1e-9);
}

TEST(PivotCalibration, RefusesWhenTheRotationWasTooSmall) {
  const Eigen::Vector3d tip(0.165, 0.0, 0.0);
  // Held nearly still: a 1° wobble does not determine the offset.
  const auto still = simulate(tip, Eigen::Vector3d(0, 0, 0), 1.0, 0.0, 0.0005, 0.3, false, 2);
  const PivotResult r = pivot_calibration(still.points, still.orientations);
  EXPECT_EQ(r.verdict, PivotVerdict::TooLittleRotation) << "condition " << r.condition;
  EXPECT_GT(r.condition, PivotParams{}.max_condition);
  // Turned about one fixed axis only: the offset along it is not determined either.
  const auto one = simulate(tip, Eigen::Vector3d(0, 0, 0), 30.0, 0.0, 0.0, 0.0, true, 2);
  EXPECT_EQ(pivot_calibration(one.points, one.orientations).verdict,
            PivotVerdict::TooLittleRotation);
  // The tip slid out of the cup half way: not a pivot.
  auto slid = simulate(tip, Eigen::Vector3d(0, 0, 0), 25.0, 40.0, 0.0005, 0.3, false, 4);
  for (std::size_t i = slid.points.size() / 2; i < slid.points.size(); ++i) {
    slid.points[i] += Eigen::Vector3d(0.02, 0.0, 0.0);
  }
  EXPECT_EQ(pivot_calibration(slid.points, slid.orientations).verdict, PivotVerdict::NotAPivot);
  // And too few samples is its own verdict.
  EXPECT_EQ(
      pivot_calibration(std::span(still.points).first(5), std::span(still.orientations).first(5))
          .verdict,
      PivotVerdict::TooFewSamples);
}

} // namespace
} // namespace fastrack::fusion
