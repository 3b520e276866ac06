// Shared Riccati recursion of the KF-PF's position filters (kfpf_position_filter.hpp).
#include <fastrack/fusion/trackers/kfpf/kfpf_position_filter.hpp>

namespace fastrack::fusion {

Eigen::Matrix3d position_transition(double dt) {
  Eigen::Matrix3d f;
  f << 1.0, dt, 0.5 * dt * dt, 0.0, 1.0, dt, 0.0, 0.0, 1.0;
  return f;
}

Eigen::Matrix3d position_process_noise(double dt, double q) {
  // Discretised white jerk (constant-acceleration model, Bar-Shalom et al.,
  // "Estimation with Applications to Tracking and Navigation", §6.2.3).
  const double d2 = dt * dt;
  const double d3 = d2 * dt;
  const double d4 = d3 * dt;
  const double d5 = d4 * dt;
  Eigen::Matrix3d m;
  m << d5 / 20.0, d4 / 8.0, d3 / 6.0, d4 / 8.0, d3 / 3.0, d2 / 2.0, d3 / 6.0, d2 / 2.0, dt;
  return q * m;
}

void SharedRiccati::reset() {
  sigma_.setZero();
  sigma_(0, 0) = params_.initial_position_sigma_m * params_.initial_position_sigma_m;
  sigma_(1, 1) = params_.initial_velocity_sigma_ms * params_.initial_velocity_sigma_ms;
  sigma_(2, 2) = params_.initial_accel_sigma_ms2 * params_.initial_accel_sigma_ms2;
}

void SharedRiccati::predict(double dt) {
  if (dt <= 0.0) {
    return;
  }
  const Eigen::Matrix3d f = position_transition(dt);
  sigma_ = f * sigma_ * f.transpose() + position_process_noise(dt, params_.jerk_density);
}

PositionGain SharedRiccati::update(int row, double variance) {
  const double s = sigma_(row, row) + variance;
  const PositionGain k = sigma_.col(row) / s;
  // Joseph-free form is enough here: Σ stays symmetric because K·Σ_row is.
  sigma_ -= k * sigma_.row(row);
  sigma_ = 0.5 * (sigma_ + sigma_.transpose()).eval();
  return k;
}

PositionGain SharedRiccati::update_position() {
  return update(0, params_.position_noise_m * params_.position_noise_m);
}

PositionGain SharedRiccati::update_acceleration() {
  return update(2, params_.accel_noise_ms2 * params_.accel_noise_ms2);
}

} // namespace fastrack::fusion
