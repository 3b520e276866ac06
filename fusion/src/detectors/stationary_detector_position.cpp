// Rule 6-4: stationary state from the gyro, the accelerometer and the position sensor.
#include <fastrack/fusion/detectors/stationary_detector_position.hpp>

#include <cmath>

namespace fastrack::fusion {
namespace {

std::size_t samples_in(double seconds_held, double rate_hz) {
  const double n = std::ceil(seconds_held * rate_hz);
  return n < 1.0 ? 1 : static_cast<std::size_t>(n);
}

} // namespace

bool window_within(const SampleWindow<Eigen::Vector3d>& w, double limit, Eigen::Vector3d* mean) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < w.size(); ++i) {
    m += w[i];
  }
  if (w.size() > 0) {
    m /= static_cast<double>(w.size());
  }
  if (mean != nullptr) {
    *mean = m;
  }
  for (std::size_t i = 0; i < w.size(); ++i) {
    if ((w[i] - m).cwiseAbs().maxCoeff() >= limit) { // (6-16) per axis
      return false;
    }
  }
  return true;
}

PositionStationaryDetector::PositionStationaryDetector(const PositionStationaryParams& params)
    : params_(params)
    , accel_(samples_in(params.t_stationary, params.rate_hz))
    , position_(samples_in(params.t_stationary, params.position_rate_hz)) {}

void PositionStationaryDetector::reset_state() {
  state_ = {};
  accel_.clear();
  position_.clear();
}

Eigen::Vector3d PositionStationaryDetector::mean_accel() const {
  if (state_.stationary && state_.accel_count > 0) {
    return state_.accel_sum / static_cast<double>(state_.accel_count);
  }
  Eigen::Vector3d m;
  window_within(accel_, 1e300, &m);
  return m;
}

bool PositionStationaryDetector::update_imu(TimeNs t, const Eigen::Vector3d& accel,
                                            const Eigen::Vector3d& gyro) {
  accel_.push(accel);
  const bool quiet = gyro.cwiseAbs().maxCoeff() <= params_.gyro_max_error;
  if (!quiet) {
    state_.gyro_quiet = false;
  } else if (!state_.gyro_quiet) {
    state_.gyro_quiet = true;
    state_.gyro_quiet_since = t;
  }
  if (state_.stationary) {
    const Eigen::Vector3d mean = state_.accel_sum / static_cast<double>(state_.accel_count);
    if (quiet && (accel - mean).cwiseAbs().maxCoeff() < params_.accel_max_noise) {
      state_.accel_sum += accel;
      ++state_.accel_count;
    } else {
      state_.stationary = false;
    }
  }
  state_.last_t = t;
  evaluate(t);
  return state_.stationary;
}

void PositionStationaryDetector::update_position(TimeNs t, const Eigen::Vector3d& p) {
  position_.push(p);
  if (state_.stationary) {
    const Eigen::Vector3d mean = state_.position_sum / static_cast<double>(state_.position_count);
    if ((p - mean).cwiseAbs().maxCoeff() < params_.position_max_error) {
      state_.position_sum += p;
      ++state_.position_count;
    } else {
      state_.stationary = false;
    }
  }
  (void)t;
}

void PositionStationaryDetector::evaluate(TimeNs t) {
  if (state_.stationary) {
    return;
  }
  const double held = params_.t_stationary - 0.5 / params_.rate_hz;
  if (!state_.gyro_quiet || seconds(t - state_.gyro_quiet_since) < held || !accel_.full() ||
      !position_.full()) {
    return;
  }
  Eigen::Vector3d accel_mean;
  Eigen::Vector3d position_mean;
  if (!window_within(accel_, params_.accel_max_noise, &accel_mean) ||
      !window_within(position_, params_.position_max_error, &position_mean)) {
    return;
  }
  state_.stationary = true;
  state_.accel_sum = accel_mean * static_cast<double>(accel_.size());
  state_.accel_count = accel_.size();
  state_.position_sum = position_mean * static_cast<double>(position_.size());
  state_.position_count = position_.size();
}

} // namespace fastrack::fusion
