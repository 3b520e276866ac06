// Automatic detection of the stationary poses of a calibration recording (§3.4).
#include <fastrack/fusion/calibration/accel_calibration.hpp>
#include <fastrack/fusion/calibration/calibration_pose_finder.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace fastrack::fusion {
namespace {

constexpr double kG = 9.8036;
constexpr double kRate = 100.0;

struct Recorder {
  std::mt19937_64 rng{42};
  std::normal_distribution<double> noise{0.0, 0.004};
  std::vector<ImuSample> samples;
  TimeNs t = 0;
  Eigen::Vector3d gain{1.01, 0.99, 1.02};
  Eigen::Vector3d bias{0.1, -0.2, 0.05};

  void emit(const Eigen::Vector3d& specific_force, const Eigen::Vector3d& gyro) {
    ImuSample s;
    s.t = t;
    s.accel = gain.cwiseProduct(specific_force) + bias +
              Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    s.gyro = gyro + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    s.seq = samples.size();
    samples.push_back(s);
    t += from_seconds(1.0 / kRate);
  }
  void hold(const Eigen::Vector3d& down, double seconds_held) {
    for (int i = 0; i < static_cast<int>(seconds_held * kRate); ++i) {
      emit(kG * down.normalized(), Eigen::Vector3d::Zero());
    }
  }
  // Turns from one face to the next, the hand shaking the sensor on the way.
  void turn(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double seconds_taken) {
    const int n = static_cast<int>(seconds_taken * kRate);
    const double angle = std::acos(std::clamp(from.normalized().dot(to.normalized()), -1.0, 1.0));
    for (int i = 0; i < n; ++i) {
      const double s = static_cast<double>(i) / n;
      const Eigen::Vector3d dir = (from.normalized() * (1 - s) + to.normalized() * s).normalized();
      const Eigen::Vector3d shake(0.8 * std::sin(12.0 * s), 0.5 * std::cos(9.0 * s), 0.0);
      emit(kG * dir + shake, Eigen::Vector3d(angle / seconds_taken, 0.2, 0.0));
    }
  }
};

TEST(CalibrationPoseFinder, FindsEachHeldFaceOnceAndIgnoresShortHoldsAndMotion) {
  Recorder rec;
  const std::vector<Eigen::Vector3d> faces{{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0},
                                           {0, 1, 0}, {0, -1, 0}, {1, 1, 1}, {-1, 0.5, 0.3}};
  Eigen::Vector3d previous = faces.front();
  for (const auto& f : faces) {
    rec.turn(previous, f, 1.5);
    rec.hold(f, 3.0);
    previous = f;
  }
  rec.turn(previous, {0.3, -0.2, 1.0}, 1.0);
  rec.hold({0.3, -0.2, 1.0}, 1.2); // too short (< 2 s): not a pose
  rec.turn({0.3, -0.2, 1.0}, faces[2], 1.0);
  rec.hold(faces[2], 4.0); // the same face again, held longer: replaces, not added

  CalibrationPoseFinderParams params;
  params.rate_hz = kRate;
  params.accel_noise = 0.03;
  params.gyro_max = 0.05;
  CalibrationPoseFinder finder(params);
  for (const auto& s : rec.samples) {
    finder.update(s);
  }
  finder.finish();
  ASSERT_EQ(finder.poses().size(), faces.size());
  for (std::size_t j = 0; j < faces.size(); ++j) {
    const Eigen::Vector3d expected = rec.gain.cwiseProduct(kG * faces[j].normalized()) + rec.bias;
    EXPECT_LT((finder.poses()[j].mean_accel - expected).norm(), 0.003) << "pose " << j;
    EXPECT_GE(finder.poses()[j].samples, 200u);
  }
  EXPECT_GE(finder.poses()[2].samples, 390u); // the longer hold of face 3 was kept

  // The found poses calibrate the sensor.
  SixPoseCalibrationParams cp;
  cp.gravity = kG;
  cp.tolerance = 1e-9;
  SixPoseCalibrator cal(cp);
  for (const auto& p : finder.poses()) {
    cal.add_pose(p.mean_accel);
  }
  ASSERT_TRUE(cal.solve());
  EXPECT_LT((cal.estimate().gain - rec.gain).norm(), 1e-3);
  EXPECT_LT((cal.estimate().bias - rec.bias).norm(), 3e-3);
}

TEST(CalibrationPoseFinder, PosesCloserThanTwoDegreesAreOnePose) {
  Recorder rec;
  rec.hold({0, 0, 1}, 3.0);
  rec.turn({0, 0, 1}, {0.02, 0, 1}, 0.5); // ~1.1°
  rec.hold({0.02, 0, 1}, 2.5);
  rec.turn({0.02, 0, 1}, {0.06, 0, 1}, 0.5); // ~3.4° from the first
  rec.hold({0.06, 0, 1}, 2.5);
  CalibrationPoseFinderParams params;
  params.rate_hz = kRate;
  params.accel_noise = 0.03;
  params.gyro_max = 0.05;
  CalibrationPoseFinder finder(params);
  for (const auto& s : rec.samples) {
    finder.update(s);
  }
  finder.finish();
  ASSERT_EQ(finder.poses().size(), 2u);
  EXPECT_GE(finder.poses()[0].samples, 290u); // the first (longer) hold of the near-duplicates
}

TEST(CalibrationPoseFinder, NoiseAboveTheLevelIsNotStill) {
  Recorder rec;
  rec.noise = std::normal_distribution<double>(0.0, 0.05);
  rec.hold({0, 0, 1}, 5.0);
  CalibrationPoseFinderParams params;
  params.rate_hz = kRate;
  params.accel_noise = 0.03;
  params.gyro_max = 0.0;
  CalibrationPoseFinder finder(params);
  for (const auto& s : rec.samples) {
    finder.update(s);
  }
  finder.finish();
  EXPECT_TRUE(finder.poses().empty());
}

} // namespace
} // namespace fastrack::fusion
