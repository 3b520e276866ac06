// Thesis Table 3-1 and the 100-simulation claim of Ch. 3 (algorithms.md §1).
#include <fastrack/core/units.hpp>
#include <fastrack/fusion/calibration/accel_calibration.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

namespace fastrack::fusion {
namespace {

// Gravity direction in the sensor frame after roll φ about x, then pitch θ about y.
Eigen::Vector3d tilt(double roll_deg, double pitch_deg, double g) {
  const double r = roll_deg * kRadPerDeg;
  const double p = pitch_deg * kRadPerDeg;
  return g * Eigen::Vector3d(-std::sin(p), std::sin(r) * std::cos(p), std::cos(r) * std::cos(p));
}

struct TableCase {
  Eigen::Vector3d gain;
  Eigen::Vector3d bias;
  int thesis_iterations; // "n - converged" row of Table 3-1
};

// Table 3-1, true values.
const std::array<TableCase, 5> kTable31{{
    {{0.24, 712, 32}, {0, 0, 0}, 1},
    {{1000, 500.0, 400}, {100.0, -100, -25}, 2},
    {{0.001, 0.5, 0.4}, {-0.1, 0.5, -1}, 2},
    {{0.06, 300, 1.4}, {-11, -1.5, 80}, 2},
    {{0.001, 0.002, 0.001}, {-100, 100, 100}, 3},
}};

// The printed digits of Table 3-1 imply g = 9.81 in the simulation: case 3's
// iteration-1 gain 0.010148 needs 9.81 (9.8036 would give 0.010155).
constexpr double kTableGravity = 9.81;

std::vector<Eigen::Vector3d> six_poses(double g) {
  // Rotations about two axes, neither the faces of a cube nor evenly spaced.
  return {tilt(5, 3, g),    tilt(95, -10, g), tilt(185, 20, g),
          tilt(-70, 35, g), tilt(20, 88, g),  tilt(-15, -80, g)};
}

SixPoseCalibrator calibrator_for(const TableCase& c, const std::vector<Eigen::Vector3d>& accel,
                                 double g) {
  SixPoseCalibrationParams params;
  params.gravity = g;
  SixPoseCalibrator cal(params);
  for (const auto& a : accel) {
    cal.add_pose(c.gain.cwiseProduct(a) + c.bias); // S = G·A + B (3-2)
  }
  return cal;
}

// Same value to `digits` significant digits; a true zero is matched to 1e-5 absolute.
bool same_digits(double value, double truth, int digits) {
  const double tol = 0.5 * std::pow(10.0, 1 - digits);
  if (truth == 0.0) {
    return std::abs(value) < 1e-5;
  }
  return std::abs(value - truth) <= tol * std::abs(truth);
}

bool reached(const AccelGainBias& est, const TableCase& c, int digits) {
  for (int a = 0; a < 3; ++a) {
    if (!same_digits(est.gain(a), c.gain(a), digits) ||
        !same_digits(est.bias(a), c.bias(a), digits)) {
      return false;
    }
  }
  return true;
}

TEST(SixPoseCalibration, Table31AllCasesReachTrueValuesWithinThreeIterations) {
  for (std::size_t i = 0; i < kTable31.size(); ++i) {
    const TableCase& c = kTable31[i];
    SixPoseCalibrator cal = calibrator_for(c, six_poses(kTableGravity), kTableGravity);
    int reached_at = 0;
    for (int k = 1; k <= 3 && reached_at == 0; ++k) {
      cal.iterate();
      if (reached(cal.estimate(), c, 5)) {
        reached_at = k;
      }
    }
    std::printf(
        "Table 3-1 simulation %zu: 5 significant digits after %d iteration(s) (thesis %d)\n", i + 1,
        reached_at, c.thesis_iterations);
    ASSERT_GT(reached_at, 0) << "simulation " << i + 1 << " not at 5 digits after 3 iterations";
    EXPECT_LE(reached_at, c.thesis_iterations) << "simulation " << i + 1;
    // It then stays there and reports convergence.
    EXPECT_TRUE(cal.solve()) << "simulation " << i + 1;
    EXPECT_TRUE(reached(cal.estimate(), c, 9)) << "simulation " << i + 1;
  }
}

TEST(SixPoseCalibration, Table31Case1ConvergesOnFirstIterationWithZeroBiases) {
  SixPoseCalibrator cal = calibrator_for(kTable31[0], six_poses(kTableGravity), kTableGravity);
  cal.iterate();
  EXPECT_TRUE(reached(cal.estimate(), kTable31[0], 9));
}

TEST(SixPoseCalibration, Table31IterationOneGainsAsPrinted) {
  // Case 2: 999.72 / 499.86 / 399.89; case 3: 0.010148 / 5.0741 / 4.0593 (Table 3-1).
  const std::array<std::pair<int, Eigen::Vector3d>, 2> printed{{
      {1, {999.72, 499.86, 399.89}},
      {2, {0.010148, 5.0741, 4.0593}},
  }};
  for (const auto& [index, gains] : printed) {
    const TableCase& c = kTable31[static_cast<std::size_t>(index)];
    SixPoseCalibrator cal = calibrator_for(c, six_poses(kTableGravity), kTableGravity);
    cal.iterate();
    for (int a = 0; a < 3; ++a) {
      EXPECT_TRUE(same_digits(cal.estimate().gain(a), gains(a), 5))
          << "case " << index + 1 << " axis " << a << ": " << cal.estimate().gain(a);
      // The bias ratio is exact from the first iteration (algorithms.md §1 step 4).
      EXPECT_TRUE(same_digits(cal.estimate().bias(a), c.bias(a), 9)) << "case " << index + 1;
    }
  }
}

TEST(SixPoseCalibration, IterationOneGainFollowsTheDroppedTermWhateverThePoses) {
  // first-iteration gain = true gain · sqrt(|g² − ε|/g²), ε = Σ (B/G)² from unit gains, zero bias.
  const double g = kTableGravity;
  const std::vector<Eigen::Vector3d> cube{tilt(0, 0, g),   tilt(90, 0, g), tilt(180, 0, g),
                                          tilt(-90, 0, g), tilt(0, 90, g), tilt(0, -90, g)};
  for (const auto& poses : {six_poses(g), cube}) {
    for (const auto& c : kTable31) {
      SixPoseCalibrator cal = calibrator_for(c, poses, g);
      cal.iterate();
      const double eps = c.bias.cwiseQuotient(c.gain).squaredNorm();
      const double factor = std::sqrt(std::abs(g * g - eps) / (g * g));
      for (int a = 0; a < 3; ++a) {
        // Case 5 (ε ≈ 2e8·g²) starts from outputs ≈ 100 ± 0.01: the first solve
        // keeps about 11 of 16 digits there.
        const double tol = eps > 1e6 * g * g ? 1e-4 : 1e-8;
        EXPECT_NEAR(cal.estimate().gain(a) / (c.gain(a) * factor), 1.0, tol) << c.gain.transpose();
      }
    }
  }
}

// Random unit vector, uniform on the sphere.
Eigen::Vector3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

struct RandomOutcome {
  int converged = 0;
  int worst_iterations = 0;
};

RandomOutcome run_random_cases(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> log_gain(-3.0, 3.0); // 0.001 .. 1000 V/(m/s²)
  std::uniform_real_distribution<double> bias(-100.0, 100.0); // ±100 V
  RandomOutcome out;
  const double g = 9.8036;
  for (int i = 0; i < count; ++i) {
    TableCase c;
    for (int a = 0; a < 3; ++a) {
      c.gain(a) = std::pow(10.0, log_gain(rng));
      c.bias(a) = bias(rng);
    }
    std::vector<Eigen::Vector3d> poses;
    while (poses.size() < 6) {
      const Eigen::Vector3d d = random_direction(rng);
      bool apart = true; // the thesis keeps poses ≥ 2° apart
      for (const auto& p : poses) {
        apart = apart && std::acos(std::clamp(p.dot(d) / g, -1.0, 1.0)) >= 2.0 * kRadPerDeg;
      }
      if (apart) {
        poses.push_back(g * d);
      }
    }
    SixPoseCalibrator cal = calibrator_for(c, poses, g);
    for (int k = 1; k <= 3; ++k) {
      cal.iterate();
      if (reached(cal.estimate(), c, 5)) {
        ++out.converged;
        out.worst_iterations = std::max(out.worst_iterations, k);
        break;
      }
    }
  }
  return out;
}

TEST(SixPoseCalibration, HundredRandomCasesAllConvergeWithinThreeIterations) {
  const RandomOutcome out = run_random_cases(100, 20260101);
  std::printf("100 random cases: %d converged to 5 digits, worst %d iteration(s)\n", out.converged,
              out.worst_iterations);
  EXPECT_EQ(out.converged, 100);
  EXPECT_LE(out.worst_iterations, 3);
}

TEST(SixPoseCalibration, ThousandRandomCasesAllConvergeWithinThreeIterations) {
  const RandomOutcome out = run_random_cases(1000, 7);
  std::printf("1000 random cases: %d converged to 5 digits, worst %d iteration(s)\n", out.converged,
              out.worst_iterations);
  EXPECT_EQ(out.converged, 1000);
}

TEST(SixPoseCalibration, StartsFromAnyPositiveGainsAndAnyBiases) {
  SixPoseCalibrationParams params;
  params.gravity = 9.8036;
  params.initial.gain = {3.0, 0.01, 250.0};
  params.initial.bias = {-40.0, 7.0, 90.0};
  SixPoseCalibrator cal(params);
  const TableCase c{{1.02, 0.98, 1.01}, {0.3, -0.2, 0.15}, 3};
  for (const auto& a : six_poses(params.gravity)) {
    cal.add_pose(c.gain.cwiseProduct(a) + c.bias);
  }
  ASSERT_TRUE(cal.solve());
  EXPECT_LE(cal.iterations(), 6);
  EXPECT_TRUE(reached(cal.estimate(), c, 8));
}

TEST(SixPoseCalibration, MorePosesSolvedByLeastSquaresAverageOutNoise) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  const TableCase c{{1.03, 0.97, 1.05}, {0.2, -0.1, 0.3}, 3};
  const double g = 9.8036;
  auto run = [&](int poses) {
    SixPoseCalibrationParams params;
    params.gravity = g;
    params.tolerance = 1e-9;
    SixPoseCalibrator cal(params);
    std::mt19937_64 dirs(11);
    for (int j = 0; j < poses; ++j) {
      const Eigen::Vector3d s = c.gain.cwiseProduct(g * random_direction(dirs)) + c.bias;
      cal.add_pose(s + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
    EXPECT_TRUE(cal.solve());
    return (cal.estimate().bias - c.bias).norm();
  };
  const double err6 = run(6);
  const double err60 = run(60);
  EXPECT_LT(err60, 0.003);
  EXPECT_LT(err60, err6);
}

TEST(SixPoseCalibration, RejectsTooFewPosesAndRotationAboutOneAxisOnly) {
  SixPoseCalibrator few;
  for (int j = 0; j < 5; ++j) {
    few.add_pose(tilt(30.0 * j, 0, 9.8));
  }
  EXPECT_THROW(few.iterate(), std::invalid_argument);

  SixPoseCalibrator one_axis; // all rolls about x: the x axis never sees gravity
  for (int j = 0; j < 6; ++j) {
    one_axis.add_pose(tilt(60.0 * j + 5.0, 0, 9.8));
  }
  EXPECT_THROW(one_axis.iterate(), std::runtime_error);
}

} // namespace
} // namespace fastrack::fusion
