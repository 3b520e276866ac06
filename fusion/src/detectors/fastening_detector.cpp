// Rules 5-4..5-7: fastening from acceleration peaks.
#include <fastrack/fusion/detectors/fastening_detector.hpp>

namespace fastrack::fusion {

bool AccelFasteningDetector::update(TimeNs t, const Eigen::Vector3d& accel) {
  const double acc_mea = accel.norm(); // (5-15)
  state_.onset = false;
  const double period = state_.window_open ? seconds(t - state_.window_start) : 1e9;
  const bool above = acc_mea > params_.peak_threshold;
  const bool below = acc_mea < params_.peak_threshold - params_.release_hysteresis;

  if (above && period > state_.window_length) {
    // Rule 5-4: the first peak of a new window.
    state_.window_open = true;
    state_.window_start = t;
    state_.window_length = params_.window_s;
    state_.peaks = 0;
    state_.peak_high = true;
  } else if (above) {
    state_.peak_high = true; // Rule 5-5
  } else if (below && state_.peak_high) {
    ++state_.peaks; // Rule 5-6: counted on the falling edge
    state_.peak_high = false;
  }

  const double now_period = state_.window_open ? seconds(t - state_.window_start) : 1e9;
  if (state_.peaks >= params_.peaks_required && now_period <= state_.window_length) {
    // Rule 5-7. Continue like Rule 4-10: a short window that one more peak refills.
    if (!state_.fastening) {
      state_.onset = true;
      ++state_.episodes;
    }
    state_.fastening = true;
    state_.last_detection = t;
    state_.window_start = t;
    state_.window_length = params_.continue_s;
    state_.peaks = params_.peaks_required - 1;
  }
  if (state_.fastening && seconds(t - state_.last_detection) > params_.hold_s) {
    state_.fastening = false;
  }
  return state_.fastening;
}

} // namespace fastrack::fusion
