// Rules 6-1..6-3: the start-up rest gives the gyro's bias and the initial tilt.
#include <fastrack/fusion/calibration/initial_rest.hpp>

namespace fastrack::fusion {

bool InitialRestEstimator::update(TimeNs t, const Eigen::Vector3d& rate,
                                  const Eigen::Vector3d& force, bool disturbed, bool moved) {
  if (state_.done) {
    return false;
  }
  if (!state_.started) {
    state_.started = true;
    state_.t_start = t;
  }
  const bool in_time = seconds(t - state_.t_start) < params_.duration_s;
  if (!in_time && (!params_.extend_over_rest || moved)) {
    state_.done = true; // Rule 6-2: the mean so far is the bias
    return false;
  }
  if (!disturbed) {
    state_.gyro_sum += rate; // Rule 6-1: sum, output ω = 0
    state_.force_sum += force;
    ++state_.samples;
    state_.bias = state_.gyro_sum / static_cast<double>(state_.samples);
  }
  return true;
}

Eigen::Vector3d InitialRestEstimator::mean_force() const {
  if (state_.samples == 0) {
    return Eigen::Vector3d::Zero();
  }
  return state_.force_sum / static_cast<double>(state_.samples);
}

} // namespace fastrack::fusion
