// The station's IMU calibration applied to each sample before any estimator sees it
// (the station file's [calibration], fitted by `fastrack calibrate`): the inverse of
// the sensor models the calibration fits,
//   accelerometer  A = T·((S − B)/G)   (3-10, with the misalignment T of the nine-parameter fit),
//   gyro           ω = (ω_meas − GB)/GG (B-1, without the acceleration sensitivity: not fitted).
// A gyro axis at the range is clipped: its true rate is unknown beyond it, and a
// tracker recognises clipping by the reading sitting on the range, so it stays as read.
#pragma once

#include <fastrack/core/samples.hpp>

#include <Eigen/Core>

namespace fastrack::fusion {

struct ImuCorrection {
  Eigen::Vector3d accel_gain{1, 1, 1};                              ///< G
  Eigen::Vector3d accel_bias{0, 0, 0};                              ///< B, m/s²
  Eigen::Matrix3d accel_misalignment = Eigen::Matrix3d::Identity(); ///< T
  Eigen::Vector3d gyro_gain{1, 1, 1};                               ///< GG
  Eigen::Vector3d gyro_bias{0, 0, 0};                               ///< GB, rad/s
  double gyro_range = 0.0; ///< rad/s; a reading this large is clipped (0: none)

  /// Unity gains, zero biases, no misalignment: the samples pass unchanged.
  bool is_identity() const;
  Eigen::Vector3d accel(const Eigen::Vector3d& raw) const;
  Eigen::Vector3d gyro(const Eigen::Vector3d& raw) const;
  /// The sample with its accel and gyro corrected (mag, time and counters as read).
  ImuSample apply(const ImuSample& raw) const;
};

} // namespace fastrack::fusion
