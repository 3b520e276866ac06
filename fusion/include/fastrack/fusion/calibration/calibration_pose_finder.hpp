// Finds the stationary poses of a calibration recording (thesis §3.4): a pose
// is a stretch of at least 2 s whose per-axis fluctuation stays below the
// accelerometer's noise level; its *average* output is what Ch. 3 uses. Poses
// closer than 2° to one already found are the same face again (Ch. 3 needs the
// poses ≥ 2° apart): the longer hold is kept.
#pragma once

#include <fastrack/fusion/detectors/stationary_detector_window.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace fastrack::fusion {

struct CalibrationPose {
  Eigen::Vector3d mean_accel{0, 0, 0}; ///< average raw accelerometer output
  Eigen::Vector3d mean_gyro{0, 0, 0};  ///< average gyro output over the same samples, rad/s
  std::size_t samples = 0;
  TimeNs t_begin = 0;
  TimeNs t_end = 0;
};

struct CalibrationPoseFinderParams {
  double rate_hz = 100.0;          ///< IMU sample rate, Hz (sizes the window)
  double window_s = 2.0;           ///< a pose must hold this long, s (§3.4: 2 s)
  double accel_noise = 0.05;       ///< max |S − mean| per axis within the window, raw units
  double gyro_max = 0.05;          ///< max ‖ω‖ within the window, rad/s (≤ 0: not checked)
  double min_separation_deg = 2.0; ///< poses closer than this are one pose
  std::size_t max_poses = 64;      ///< storage reserved at construction
};

struct CalibrationPoseFinderState {
  bool in_pose = false;   ///< the current window is still
  CalibrationPose open{}; ///< the pose being accumulated (sums until closed)
  Eigen::Vector3d sum_accel{0, 0, 0};
  Eigen::Vector3d sum_gyro{0, 0, 0};
};

class CalibrationPoseFinder {
public:
  explicit CalibrationPoseFinder(const CalibrationPoseFinderParams& params = {});

  void update(const ImuSample& sample);
  /// Closes a pose still open at the end of the recording.
  void finish();

  const std::vector<CalibrationPose>& poses() const { return poses_; }
  bool in_pose() const { return state_.in_pose; }
  /// Samples of the current still stretch (0 when moving): for live guidance.
  std::size_t still_samples() const;
  std::size_t window_samples() const { return window_.capacity(); }
  const CalibrationPoseFinderParams& params() const { return params_; }
  const CalibrationPoseFinderState& state() const { return state_; }
  void reset_state();

private:
  bool window_still() const;
  void close_pose();

  CalibrationPoseFinderParams params_;
  CalibrationPoseFinderState state_;
  SampleWindow<ImuSample> window_;
  std::size_t still_run_ = 0;
  std::vector<CalibrationPose> poses_;
};

/// Angle between two mean accelerometer outputs, degrees.
double pose_separation_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

} // namespace fastrack::fusion
