// The Appendix B gain/sensitivity method.
#include <fastrack/fusion/calibration/gyro_calibration.hpp>

#include <cmath>

namespace fastrack::fusion {

Eigen::Vector3d gyro_acceleration_sensitivity(const Eigen::Vector3d& accel_1,
                                              const Eigen::Vector3d& gyro_1,
                                              const Eigen::Vector3d& accel_2,
                                              const Eigen::Vector3d& gyro_2, double min_delta) {
  Eigen::Vector3d gas = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a) {
    const double da = accel_1(a) - accel_2(a);
    if (std::abs(da) >= min_delta) {
      gas(a) = (gyro_1(a) - gyro_2(a)) / da; // (B-2)
    }
  }
  return gas;
}

Eigen::Vector3d gyro_bias_from_pose(const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro,
                                    const Eigen::Vector3d& sensitivity) {
  return gyro - sensitivity.cwiseProduct(accel); // (B-1) with ω = 0
}

void GyroTurnGain::update(TimeNs t, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) {
  const Eigen::Vector3d rate = gyro - params_.bias - params_.sensitivity.cwiseProduct(accel);
  if (state_.started) {
    state_.integral += rate * seconds(t - state_.t_last); // (B-3)
  }
  state_.started = true;
  state_.t_last = t;
}

double GyroTurnGain::gain(int axis) const {
  return std::abs(state_.integral(axis)) / params_.turn_rad; // (B-5)
}

} // namespace fastrack::fusion
