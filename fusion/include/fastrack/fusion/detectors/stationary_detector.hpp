// Stationary state from the IMU alone (thesis §4.4.1, Rule 4-1): over the last
// 1 s, |‖a‖ − g_l| below the accelerometer's maximum error (4-14), ‖ω‖ below
// the gyro's (4-15), and the fluctuation ‖a − mean(a)‖ below the maximum
// noise (4-16). While stationary the average keeps growing (Rule 4-2, n ← n+1),
// which is what the tilt correction uses.
#pragma once

#include <fastrack/fusion/detectors/stationary_detector_window.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

namespace fastrack::fusion {

struct ImuStationaryParams {
  double gravity = 9.8036; ///< g_l, m/s²
  double rate_hz = 100.0;  ///< IMU sample rate, Hz (sizes the window)
  double window_s = 1.0;   ///< conditions must hold this long, s (Rule 4-1: 1 s)
  /// ‖A_max_error‖, m/s²: bias + non-linearity + noise of the accelerometers (choice for a
  /// 3DM-GX2, whose accelerometer bias stability is ±0.1 m/s² per axis).
  double accel_max_error = 0.3;
  /// ‖ω_max_error‖, rad/s: bias + random walk + noise of the gyros (choice, ≈ 3°/s).
  double gyro_max_error = 0.05;
  /// ‖A_max_noise‖, m/s²: largest fluctuation of a resting accelerometer (choice).
  double accel_max_noise = 0.15;
};

struct ImuStationaryState {
  bool stationary = false;
  TimeNs quiet_since = 0; ///< first sample of the current run meeting (4-14), (4-15)
  bool quiet = false;
  Eigen::Vector3d sum{0, 0, 0}; ///< Σ a since the stationary state began
  std::size_t count = 0;        ///< n of (4-17)
  TimeNs stationary_since = 0;
};

class ImuStationaryDetector {
public:
  explicit ImuStationaryDetector(const ImuStationaryParams& params = {});

  /// One sample (accelerometer m/s², gyro rad/s, any body frame). Returns stationary().
  bool update(TimeNs t, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro);

  bool stationary() const { return state_.stationary; }
  /// Average specific force over the stationary period (or the last window), m/s².
  Eigen::Vector3d mean_accel() const;
  TimeNs stationary_since() const { return state_.stationary_since; }
  const ImuStationaryParams& params() const { return params_; }
  const ImuStationaryState& state() const { return state_; }
  void reset_state();

private:
  bool window_steady() const;

  ImuStationaryParams params_;
  ImuStationaryState state_;
  SampleWindow<Eigen::Vector3d> window_;
};

} // namespace fastrack::fusion
