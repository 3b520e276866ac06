// Six- vs nine-parameter accelerometer models on a simulated IMU with misalignment.
#include <fastrack/fusion/calibration/accel_calibration.hpp>
#include <fastrack/fusion/calibration/accel_calibration_misalignment.hpp>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

namespace fastrack::fusion {
namespace {

constexpr double kG = 9.8036;

Eigen::Vector3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// A simulated sensor: raw = G ⊙ (T·A) + B + noise, T a general (not triangular)
// misalignment / cross-axis matrix near identity.
struct SimulatedImu {
  Eigen::Vector3d gain{1.02, 0.97, 1.01};
  Eigen::Vector3d bias{0.25, -0.15, 0.4};
  Eigen::Matrix3d t;
  double noise = 0.0005; // m/s², on each pose's average

  explicit SimulatedImu(double misalignment) {
    t << 1.0, misalignment, -0.5 * misalignment, -0.7 * misalignment, 1.0, 1.2 * misalignment,
        0.4 * misalignment, -misalignment, 1.0;
  }
  std::vector<Eigen::Vector3d> poses(int count, std::uint64_t seed) const {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, noise);
    std::vector<Eigen::Vector3d> out;
    for (int j = 0; j < count; ++j) {
      const Eigen::Vector3d a = kG * random_direction(rng);
      out.push_back(gain.cwiseProduct(t * a) + bias + Eigen::Vector3d(n(rng), n(rng), n(rng)));
    }
    return out;
  }
};

struct Fitted {
  AccelGainBias six;
  AccelMisalignmentModel nine;
};

Fitted fit(const std::vector<Eigen::Vector3d>& poses) {
  SixPoseCalibrationParams p6;
  p6.gravity = kG;
  p6.tolerance = 1e-9;
  SixPoseCalibrator six(p6);
  NineParamCalibrationParams p9;
  p9.gravity = kG;
  NineParamCalibrator nine(p9);
  for (const auto& s : poses) {
    six.add_pose(s);
    nine.add_pose(s);
  }
  EXPECT_TRUE(six.solve());
  EXPECT_TRUE(nine.solve(AccelMisalignmentModel::from(six.estimate())));
  return {six.estimate(), nine.estimate()};
}

TEST(NineParamCalibration, BeatsSixParameterModelWhenMisalignmentIsPresent) {
  const SimulatedImu imu(0.01); // ~0.6° misalignment / 1 % cross-axis
  const Fitted f = fit(imu.poses(24, 1));
  const auto held_out = imu.poses(40, 2); // judged on poses the fit never saw
  const CalibrationResiduals r6 = calibration_residuals(held_out, f.six, kG);
  const CalibrationResiduals r9 = calibration_residuals(held_out, f.nine, kG);
  RecordProperty("six_rms", std::to_string(r6.rms));
  RecordProperty("six_max", std::to_string(r6.max));
  RecordProperty("nine_rms", std::to_string(r9.rms));
  RecordProperty("nine_max", std::to_string(r9.max));
  std::printf("held-out residuals |‖A‖-g|: six-parameter rms %.5f max %.5f m/s², "
              "nine-parameter rms %.5f max %.5f m/s²\n",
              r6.rms, r6.max, r9.rms, r9.max);
  EXPECT_GT(r6.rms, 0.005); // misalignment shows through the six-parameter model
  EXPECT_LT(r9.rms, 0.003); // the nine-parameter model is down at the noise level
  EXPECT_LT(r9.rms, 0.1 * r6.rms);
  EXPECT_LT(r9.max, r6.max);
}

TEST(NineParamCalibration, RecoversGainAndBiasAndAgreesWithSixParameterWithoutMisalignment) {
  SimulatedImu imu(0.0);
  imu.noise = 0.0;
  const Fitted f = fit(imu.poses(15, 5));
  EXPECT_LT((f.nine.bias - imu.bias).norm(), 1e-6);
  EXPECT_LT((f.nine.gain() - imu.gain).norm(), 1e-6);
  EXPECT_LT((f.nine.misalignment() - Eigen::Matrix3d::Identity()).norm(), 1e-6);
  EXPECT_LT((f.six.bias - imu.bias).norm(), 1e-6);
}

TEST(NineParamCalibration, RecoversTriangularMisalignmentExactly) {
  SimulatedImu imu(0.0);
  imu.noise = 0.0;
  imu.t << 1.0, 0.012, -0.008, 0.0, 1.0, 0.015, 0.0, 0.0, 1.0; // upper triangular: identifiable
  const Fitted f = fit(imu.poses(20, 9));
  // M = T⁻¹·diag(1/G): the model undoes exactly what the sensor did.
  const Eigen::Matrix3d m_expected = (imu.gain.asDiagonal() * imu.t).inverse();
  EXPECT_LT((f.nine.m - m_expected).norm(), 1e-7) << f.nine.m << "\n" << m_expected;
  EXPECT_LT((f.nine.bias - imu.bias).norm(), 1e-7);
}

TEST(NineParamCalibration, NeedsNinePoses) {
  NineParamCalibrator nine;
  for (int j = 0; j < 8; ++j) {
    nine.add_pose(Eigen::Vector3d(j, 1, 9));
  }
  EXPECT_THROW(nine.solve(AccelMisalignmentModel{}), std::invalid_argument);
}

} // namespace
} // namespace fastrack::fusion
