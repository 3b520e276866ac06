// Rules 4-3..4-10: fastening from acceleration and magnetic-field peaks.
#include <fastrack/fusion/detectors/fastening_detector_mag.hpp>

#include <cmath>

namespace fastrack::fusion {

bool MagFasteningDetector::update(TimeNs t, const Eigen::Vector3d& accel,
                                  const Eigen::Vector3d& mag) {
  auto& s = state_;
  s.onset = false;
  if (s.started) {
    s.fasten_time += seconds(t - s.last_t); // Rule 4-11, ELSE: fasten_time + 1 sample
  }
  s.started = true;
  s.last_t = t;

  const double acc = std::abs(accel.norm() - params_.gravity); // (4-14)
  const double m = mag.norm();
  const double dm = s.have_mag ? m - s.pre_mag : 0.0;
  s.pre_mag = m;
  s.have_mag = true;
  const bool in_window = s.fasten_time < params_.window_s;

  if (acc > params_.accel_peak && !in_window) { // Rule 4-3: open a window
    s.fasten_time = 0.0;
    s.acc_peak = 0;
    s.mag_peak = 0;
    s.acc_peak_high = true;
    s.mag_peak_high = false;
    s.fasten_accel = false;
    s.fasten_mag = false;
  } else if (acc < params_.accel_peak && s.acc_peak_high) { // Rule 4-4
    ++s.acc_peak;
    s.acc_peak_high = false;
  } else if (acc > params_.accel_peak && !s.acc_peak_high) { // Rule 4-5
    s.acc_peak_high = true;
  }
  const bool window = s.fasten_time < params_.window_s;
  if (s.acc_peak > params_.accel_peaks_over && window) { // Rule 4-6
    s.fasten_accel = true;
  }
  if (dm > params_.mag_step && window) { // Rule 4-7
    s.mag_peak_high = true;
  } else if (dm < -params_.mag_step && s.mag_peak_high) { // Rule 4-8
    ++s.mag_peak;
    s.mag_peak_high = false;
  }
  if (s.mag_peak > params_.mag_peaks_over && window) { // Rule 4-9
    s.fasten_mag = true;
  }
  if (s.fasten_accel && s.fasten_mag && window) { // Rule 4-10
    if (!s.fastening) {
      s.onset = true;
      ++s.episodes;
    }
    s.fastening = true;
    s.last_detection = t;
    s.fasten_time = params_.window_s - params_.continue_s; // 0.05 s left in the window
    s.acc_peak = params_.accel_peaks_over;
    s.mag_peak = params_.mag_peaks_over;
    s.fasten_accel = false;
    s.fasten_mag = false;
  }
  if (s.fastening && seconds(t - s.last_detection) > params_.hold_s) {
    s.fastening = false;
  }
  return s.fastening;
}

} // namespace fastrack::fusion
