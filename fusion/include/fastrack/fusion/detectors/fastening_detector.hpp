// Fastening from the acceleration alone (thesis §5.3.2, Rules 5-4..5-7):
// Acc_mea = ‖a‖ (5-15) above 20 m/s² makes a peak, counted on its falling
// edge; three peaks within 0.1 s of the first ⇒ fastening. That separates
// fastening (high frequency, high magnitude) from free-running in the air
// (high frequency, low magnitude), hand shaking (low frequency, high
// magnitude) and normal motion (Fig. 5-5). Thresholds are per tool and
// workpiece. Once fastening, each further peak within 0.05 s keeps it so
// (the continuation of Rule 4-10); it ends `hold_s` after the last detection.
#pragma once

#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

namespace fastrack::fusion {

struct AccelFasteningParams {
  double peak_threshold = 20.0; ///< Acc_mea above this is a peak, m/s² (Rule 5-4)
  /// A peak ends (falling edge) below peak_threshold − this, m/s². The thesis counts the
  /// edge at the threshold itself; a little hysteresis (choice) stops a slow, noisy peak
  /// from chattering across the threshold into several.
  double release_hysteresis = 1.0;
  double window_s = 0.1;    ///< the peaks must fall within this, s (Rule 5-7)
  int peaks_required = 3;   ///< Rule 5-7
  double continue_s = 0.05; ///< after a detection, the next peak must come within this, s
  /// fastening() stays true this long after the last detection, s (choice: long enough that
  /// a 0.05 s continuation missed by one peak does not split one rundown into two).
  double hold_s = 0.3;
};

struct AccelFasteningState {
  bool window_open = false;   ///< fastening_period is running
  TimeNs window_start = 0;    ///< when fastening_period was set to 0
  double window_length = 0.0; ///< current window length, s
  int peaks = 0;              ///< `peak`
  bool peak_high = false;     ///< `peak_high`
  bool fastening = false;
  bool onset = false; ///< this sample began a fastening
  TimeNs last_detection = 0;
  int episodes = 0; ///< fastenings detected so far
};

class AccelFasteningDetector {
public:
  explicit AccelFasteningDetector(const AccelFasteningParams& params = {})
      : params_(params) {}

  /// One accelerometer sample (m/s², specific force). Returns fastening().
  bool update(TimeNs t, const Eigen::Vector3d& accel);

  bool fastening() const { return state_.fastening; }
  /// True for the one sample on which a fastening began.
  bool onset() const { return state_.onset; }
  int episodes() const { return state_.episodes; }
  const AccelFasteningState& state() const { return state_; }
  void set_state(const AccelFasteningState& state) { state_ = state; }
  void reset_state() { state_ = {}; }

private:
  AccelFasteningParams params_;
  AccelFasteningState state_;
};

} // namespace fastrack::fusion
