// Pivot calibration from the gyro and the balancer (refine_pivot) on synthetic pivots:
// the tool turned smoothly about the cup, ±25° about the fixed x-axis and then the
// y-axis, as a person does it; the gyro with a bias, a gain error and noise; the tracker's
// start orientation off by most of a degree; the balancer's readings with noise and the
// slow error of thesis Fig. 6-15 (sinusoids of 0.1, 0.15 and 0.3 rad/s).
#include <fastrack/fusion/calibration/pivot_refinement.hpp>
#include <fastrack/fusion/quaternion.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace fastrack::fusion {
namespace {

constexpr double kRad = std::numbers::pi / 180.0;

struct PivotSetup {
  Eigen::Vector3d tip{0.160, 0.0, -0.040}; // the thesis' L (§6.5.1, (6-21))
  Eigen::Vector3d cup{-0.40, -0.34, 0.0};
  double tilt_deg = 25.0;
  bool one_axis = false;
  Eigen::Vector3d gyro_bias_dps{0.2, -0.15, 0.25};
  Eigen::Vector3d gyro_gain{0.003, -0.002, 0.001};
  double gyro_noise_dps = 0.05;
  double start_error_deg = 0.8;
  double point_noise_m = 0.0001; ///< the thesis' balancer has none (§6.4.1): vibration
  double drift_m = 0.0006;       ///< amplitude of each axis' slow error
  double lift_m = 0.0;           ///< the tip rises this much over the last 0.25 s
  double slide_m = 0.0;          ///< the tip slides this far in x half way
  unsigned seed = 1;
};

// 0.5 s at rest, 4 s about x, 4 s about y, 0.5 s at rest; each sweep one smooth
// out-and-back of ±tilt (zero rate and acceleration at its ends, as a hand moves).
Eigen::Quaterniond true_orientation(const PivotSetup& p, double t) {
  const auto sweep = [&](double from) {
    const double u = (t - from) / 4.0;
    if (u <= 0.0 || u >= 1.0) {
      return 0.0;
    }
    const double s = std::sin(std::numbers::pi * u);
    return 1.54 * p.tilt_deg * kRad * std::sin(2.0 * std::numbers::pi * u) * s * s;
  };
  const Eigen::Quaterniond hanging(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  return Eigen::Quaterniond(
             Eigen::AngleAxisd(sweep(0.5), Eigen::Vector3d::UnitX()) *
             Eigen::AngleAxisd(p.one_axis ? 0.0 : sweep(4.5), Eigen::Vector3d::UnitY())) *
         hanging;
}

PivotMotion simulate(const PivotSetup& p) {
  std::mt19937 rng(p.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto noise3 = [&](double sigma) -> Eigen::Vector3d {
    return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * sigma;
  };
  PivotMotion m;
  const double dt = 0.01;
  for (int k = 0; k <= 900; ++k) {
    const double t = k * dt;
    // The body rate: the turn over ±0.5 ms about t.
    const Eigen::AngleAxisd step(true_orientation(p, t - 5e-4).conjugate() *
                                 true_orientation(p, t + 5e-4));
    const Eigen::Vector3d rate = step.axis() * step.angle() / 1e-3;
    m.rate_t.push_back(t);
    m.rates.push_back(rate.cwiseProduct(Eigen::Vector3d::Ones() + p.gyro_gain) +
                      p.gyro_bias_dps * kRad + noise3(p.gyro_noise_dps * kRad));
    // The balancer's reading 4 ms later (its own clock's phase).
    const double tp = t + 0.004;
    Eigen::Vector3d tip_at = p.cup;
    if (tp > 8.75) {
      tip_at.z() += p.lift_m * (tp - 8.75) / 0.25;
    }
    if (tp > 4.5) {
      tip_at.x() += p.slide_m;
    }
    const Eigen::Vector3d slow(p.drift_m * std::sin(0.1 * tp + 0.3),
                               p.drift_m * std::sin(0.15 * tp + 1.1),
                               p.drift_m * std::sin(0.3 * tp + 2.0));
    m.point_t.push_back(tp);
    m.points.push_back(tip_at - true_orientation(p, tp) * p.tip + slow + noise3(p.point_noise_m));
  }
  m.start = Eigen::Quaterniond(Eigen::AngleAxisd(p.start_error_deg * kRad,
                                                 Eigen::Vector3d(1.0, 2.0, 0.5).normalized())) *
            true_orientation(p, 0.0);
  return m;
}

// The orientations the gyro gives from the tracker's start as read, without refinement.
std::vector<Eigen::Quaterniond> integrated_as_read(const PivotMotion& m) {
  std::vector<Eigen::Quaterniond> at_points;
  Eigen::Quaterniond q = m.start;
  std::size_t k = 0;
  for (const double tp : m.point_t) {
    while (k + 1 < m.rate_t.size() && m.rate_t[k + 1] <= tp) {
      q = integrate_body_rate(q, 0.5 * (m.rates[k] + m.rates[k + 1]),
                              m.rate_t[k + 1] - m.rate_t[k]);
      ++k;
    }
    at_points.push_back(integrate_body_rate(q, m.rates[k], tp - m.rate_t[k]));
  }
  return at_points;
}

TEST(PivotRefinement, RecoversTheTipOffsetTheGyroAsReadDoesNot) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    PivotSetup p;
    p.seed = seed;
    const PivotMotion m = simulate(p);
    // What the plain fit makes of the same data: the start's error and the bias over
    // 9 s (about 2°) put the tip offset well beyond the 1 mm bound.
    const PivotResult plain = pivot_calibration(m.points, integrated_as_read(m));
    EXPECT_GT((plain.tip_offset - p.tip).norm(), 0.0015) << "seed " << seed;
    const PivotRefinement r = refine_pivot(m);
    ASSERT_EQ(r.fit.verdict, PivotVerdict::Ok) << "seed " << seed;
    // Within the 1 mm of issue 14 with a margin: what is left is mostly the gyro's gain,
    // which the pivot shows only in the arc's curvature (seeds 1-12: 0.14-0.61 mm).
    EXPECT_LT((r.fit.tip_offset - p.tip).norm(), 0.0008)
        << "seed " << seed << ": " << r.fit.tip_offset.transpose();
    EXPECT_LT((r.fit.pivot - p.cup).norm(), 0.002) << "seed " << seed; // and the slow error
    EXPECT_LT(r.fit.rms_residual_m, 0.001) << "seed " << seed;
    EXPECT_GT(r.fit.rotation_deg, 20.0);
  }
}

TEST(PivotRefinement, FitsTheTrackersStartAndTheGyrosBias) {
  PivotSetup p;
  const PivotRefinement r = refine_pivot(simulate(p));
  ASSERT_EQ(r.fit.verdict, PivotVerdict::Ok);
  EXPECT_NEAR(r.start_correction_deg, p.start_error_deg, 0.1);
  EXPECT_LT((r.gyro_bias - p.gyro_bias_dps * kRad).norm(), 0.02 * kRad)
      << r.gyro_bias.transpose() / kRad;
}

TEST(PivotRefinement, FollowsTheBalancersDriftingReadingOfTheCup) {
  // The slow error at its thesis bound (7 mm, Fig. 6-15 / §5.3.3): each axis 4 mm.
  PivotSetup p;
  p.drift_m = 0.004;
  const PivotRefinement r = refine_pivot(simulate(p));
  ASSERT_EQ(r.fit.verdict, PivotVerdict::Ok);
  EXPECT_LT((r.fit.tip_offset - p.tip).norm(), 0.001) << r.fit.tip_offset.transpose();
  EXPECT_GT(r.balancer_drift_m.norm(), 0.002); // it did see the reading move
  EXPECT_LT(r.fastest_drift_ms, PivotRefineParams{}.max_drift_rate_ms);
  // Held fixed (the knots' rate prior tight), the drift lands in the tip offset.
  PivotRefineParams fixed;
  fixed.drift_sigma_ms = 1e-9;
  const PivotRefinement held = refine_pivot(simulate(p), {}, fixed);
  EXPECT_GT((held.fit.tip_offset - p.tip).norm(), 0.001) << held.fit.tip_offset.transpose();
}

TEST(PivotRefinement, TrimsTheTipLiftingOutOfTheCup) {
  PivotSetup p;
  p.lift_m = 0.008;
  const PivotRefinement r = refine_pivot(simulate(p));
  ASSERT_EQ(r.fit.verdict, PivotVerdict::Ok);
  EXPECT_GE(r.fit.trimmed, 10);
  EXPECT_LE(r.fit.trimmed, 40);
  EXPECT_EQ(r.fit.first, 0); // only the end lifts
  EXPECT_LT((r.fit.tip_offset - p.tip).norm(), 0.0003) << r.fit.tip_offset.transpose();
  EXPECT_LT(r.fit.max_residual_m, 0.002);
}

TEST(PivotRefinement, RefusesATurnAboutOneAxisAndATipThatSlid) {
  PivotSetup one;
  one.one_axis = true;
  // About x alone, with the tip nearly along x: the lever's direction does not tell the
  // offset along the axis, nor the start's turn about it.
  EXPECT_EQ(refine_pivot(simulate(one)).fit.verdict, PivotVerdict::TooLittleRotation);
  PivotSetup slid;
  slid.slide_m = 0.015;
  EXPECT_EQ(refine_pivot(simulate(slid)).fit.verdict, PivotVerdict::NotAPivot);
  // Nothing to fit.
  EXPECT_EQ(refine_pivot(PivotMotion{}).fit.verdict, PivotVerdict::TooFewSamples);
}

} // namespace
} // namespace fastrack::fusion
