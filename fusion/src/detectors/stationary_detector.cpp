// Rule 4-1: IMU-only stationary state.
#include <fastrack/fusion/detectors/stationary_detector.hpp>

#include <cmath>

namespace fastrack::fusion {
namespace {

std::size_t samples_in(double seconds_held, double rate_hz) {
  const double n = std::ceil(seconds_held * rate_hz);
  return n < 1.0 ? 1 : static_cast<std::size_t>(n);
}

} // namespace

ImuStationaryDetector::ImuStationaryDetector(const ImuStationaryParams& params)
    : params_(params)
    , window_(samples_in(params.window_s, params.rate_hz)) {}

void ImuStationaryDetector::reset_state() {
  state_ = {};
  window_.clear();
}

Eigen::Vector3d ImuStationaryDetector::mean_accel() const {
  if (state_.stationary && state_.count > 0) {
    return state_.sum / static_cast<double>(state_.count);
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < window_.size(); ++i) {
    mean += window_[i];
  }
  return window_.size() > 0 ? Eigen::Vector3d(mean / static_cast<double>(window_.size())) : mean;
}

bool ImuStationaryDetector::window_steady() const {
  const Eigen::Vector3d mean = mean_accel();
  for (std::size_t i = 0; i < window_.size(); ++i) {
    if ((window_[i] - mean).norm() >= params_.accel_max_noise) { // (4-16)
      return false;
    }
  }
  return true;
}

bool ImuStationaryDetector::update(TimeNs t, const Eigen::Vector3d& accel,
                                   const Eigen::Vector3d& gyro) {
  window_.push(accel);
  const double acc = std::abs(accel.norm() - params_.gravity); // (4-14)
  const double ang_vel = gyro.norm();                          // (4-15)
  const bool quiet = acc < params_.accel_max_error && ang_vel < params_.gyro_max_error;
  if (!quiet) {
    state_.quiet = false;
  } else if (!state_.quiet) {
    state_.quiet = true;
    state_.quiet_since = t;
  }

  if (state_.stationary) {
    // Rule 4-2: stay while each new sample fits the growing average.
    const Eigen::Vector3d mean = state_.sum / static_cast<double>(state_.count);
    if (quiet && (accel - mean).norm() < params_.accel_max_noise) {
      state_.sum += accel;
      ++state_.count;
    } else {
      state_.stationary = false;
      state_.sum.setZero();
      state_.count = 0;
    }
  } else if (quiet && window_.full() &&
             seconds(t - state_.quiet_since) + 1.0 / params_.rate_hz >= params_.window_s - 1e-9 &&
             window_steady()) {
    // Rule 4-1: every condition held for the last second.
    state_.stationary = true;
    state_.stationary_since = t;
    state_.sum.setZero();
    for (std::size_t i = 0; i < window_.size(); ++i) {
      state_.sum += window_[i];
    }
    state_.count = window_.size();
  }
  return state_.stationary;
}

} // namespace fastrack::fusion
