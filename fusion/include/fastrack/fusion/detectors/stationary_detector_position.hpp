// Stationary state with the position sensor (thesis §6.3.1, Rule 6-4): per
// axis |ω| ≤ ω_max_error, Acc_fluc < A_max_noise and Pos_fluc < P_max_error
// (6-16, 6-17) for the last t_stationary seconds. The KF-PF then zeroes ω and
// extends its likelihood window (no resampling while still).
#pragma once

#include <fastrack/fusion/detectors/stationary_detector_window.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

namespace fastrack::fusion {

struct PositionStationaryParams {
  double rate_hz = 100.0;            ///< IMU sample rate, Hz
  double position_rate_hz = 100.0;   ///< balancer sample rate, Hz
  double t_stationary = 1.0;         ///< s (the thesis: 1 s; application dependent)
  double gyro_max_error = 0.03;      ///< per axis, rad/s (choice)
  double accel_max_noise = 0.15;     ///< per axis, m/s² (choice)
  double position_max_error = 0.002; ///< per axis fluctuation, m (choice; MPSE is absolute)
};

struct PositionStationaryState {
  bool stationary = false;
  bool gyro_quiet = false;
  TimeNs gyro_quiet_since = 0;
  TimeNs last_t = 0;
  Eigen::Vector3d accel_sum{0, 0, 0}; ///< growing averages while stationary
  std::size_t accel_count = 0;
  Eigen::Vector3d position_sum{0, 0, 0};
  std::size_t position_count = 0;
};

class PositionStationaryDetector {
public:
  explicit PositionStationaryDetector(const PositionStationaryParams& params = {});

  bool update_imu(TimeNs t, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro);
  void update_position(TimeNs t, const Eigen::Vector3d& p);

  bool stationary() const { return state_.stationary; }
  Eigen::Vector3d mean_accel() const;
  const PositionStationaryState& state() const { return state_; }
  void reset_state();

private:
  void evaluate(TimeNs t);

  PositionStationaryParams params_;
  PositionStationaryState state_;
  SampleWindow<Eigen::Vector3d> accel_;
  SampleWindow<Eigen::Vector3d> position_;
};

/// True when every sample of `w` is within `limit` (per axis) of the window's mean.
bool window_within(const SampleWindow<Eigen::Vector3d>& w, double limit, Eigen::Vector3d* mean);

} // namespace fastrack::fusion
