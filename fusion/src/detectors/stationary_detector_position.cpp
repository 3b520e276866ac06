// Rule 6-4: stationary state from the gyro, the accelerometer and the position sensor.
#include <fastrack/fusion/detectors/stationary_detector_position.hpp>

#include <algorithm>

namespace fastrack::fusion {

void PositionStationaryDetector::break_quiet_run(TimeNs t) {
  state_.quiet_since = t;
  state_.accel_count = 0;
  state_.position_count = 0;
  state_.stationary = false;
}

bool PositionStationaryDetector::update_imu(TimeNs t, const Eigen::Vector3d& accel,
                                            const Eigen::Vector3d& rate) {
  if (!state_.started) {
    state_.started = true;
    state_.quiet_since = t;
  }
  const bool rate_quiet = rate.cwiseAbs().maxCoeff() <= params_.gyro_max_error;
  const bool accel_quiet =
      state_.accel_count == 0 ||
      (accel - state_.accel_mean).cwiseAbs().maxCoeff() < params_.accel_max_noise; // (6-16)
  state_.imu_moving = !rate_quiet || !accel_quiet;
  if (state_.imu_moving) {
    break_quiet_run(t);
  }
  ++state_.accel_count;
  state_.accel_mean += (accel - state_.accel_mean) / static_cast<double>(state_.accel_count);
  state_.stationary = seconds(t - state_.quiet_since) >= params_.t_stationary;
  return state_.stationary;
}

bool PositionStationaryDetector::update_position(TimeNs t, const Eigen::Vector3d& p) {
  const bool moved =
      state_.position_count > 0 &&
      (p - state_.position_mean).cwiseAbs().maxCoeff() >= params_.position_max_error; // (6-17)
  if (moved) {
    break_quiet_run(t);
  }
  ++state_.position_count;
  const double forget = std::max(1.0 / static_cast<double>(state_.position_count),
                                 params_.position_period_s / params_.t_stationary);
  state_.position_mean += (p - state_.position_mean) * std::min(1.0, forget);
  return moved;
}

} // namespace fastrack::fusion
