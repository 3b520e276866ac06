// Fastening from acceleration and magnetic field (thesis §4.4.3, Rules
// 4-3..4-10): within 0.1 s at least 2 gravity-free acceleration peaks
// (Acc = |‖a‖ − g_l| > 1 m/s², (4-14)) AND more than 3 peaks of the change of
// ‖m‖ between samples beyond ±0.02 G (the motor current's signature). Running
// the tool in the air moves the field but not the IMU; moving the tool moves
// the IMU but not the motor. After a detection the window counter is set to
// 0.05 s, so a continuous fastening stays detected.
#pragma once

#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

namespace fastrack::fusion {

struct MagFasteningParams {
  double gravity = 9.8036;  ///< g_l, m/s²
  double accel_peak = 1.0;  ///< gravity-free acceleration peak level, m/s² (Rule 4-3)
  double mag_step = 0.02;   ///< |mag − pre_mag| for a field peak, gauss (Rule 4-7)
  double window_s = 0.1;    ///< fasten_time limit, s (0.1 s × 200 Hz samples)
  double continue_s = 0.05; ///< fasten_time after a detection, s (Rule 4-10)
  int accel_peaks_over = 1; ///< Fasten_Accel when Acc_peak > this (Rule 4-6)
  int mag_peaks_over = 3;   ///< Fasten_Mag when Mag_peak > this (Rule 4-9)
  double hold_s = 0.3;      ///< fastening() stays true this long after a detection, s (choice)
};

struct MagFasteningState {
  double fasten_time = 1e9; ///< s since the window opened (starts expired)
  TimeNs last_t = 0;
  bool started = false;
  int acc_peak = 0;
  bool acc_peak_high = false;
  int mag_peak = 0;
  bool mag_peak_high = false;
  bool fasten_accel = false;
  bool fasten_mag = false;
  double pre_mag = 0.0;
  bool have_mag = false;
  bool fastening = false;
  bool onset = false;
  TimeNs last_detection = 0;
  int episodes = 0;
};

class MagFasteningDetector {
public:
  explicit MagFasteningDetector(const MagFasteningParams& params = {})
      : params_(params) {}

  /// Accelerometer (m/s²) and magnetometer (gauss) of one sample. Returns fastening().
  bool update(TimeNs t, const Eigen::Vector3d& accel, const Eigen::Vector3d& mag);

  bool fastening() const { return state_.fastening; }
  bool onset() const { return state_.onset; }
  int episodes() const { return state_.episodes; }
  const MagFasteningState& state() const { return state_; }
  void set_state(const MagFasteningState& state) { state_ = state; }
  void reset_state() { state_ = {}; }

private:
  MagFasteningParams params_;
  MagFasteningState state_;
};

} // namespace fastrack::fusion
