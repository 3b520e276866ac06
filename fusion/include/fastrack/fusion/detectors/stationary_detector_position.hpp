// Stationary state with the position sensor (thesis §6.3.1, Rule 6-4): per
// axis |ω| ≤ ω_max_error and |a − mean a| < A_max_noise (6-16), and per axis
// |p − mean p| < P_max_error (6-17), for the last t_stationary seconds. The
// KF-PF then zeroes ω and extends its likelihood window (no resampling while
// still).
//
// The means are running means over the quiet run, so nothing is stored per
// sample. The position's mean forgets over t_stationary (choice): the
// balancer's error drifts slowly (thesis Fig. 6-15, up to ~1 mm/s), and against
// the mean of a long rest that drift alone broke the rest every few seconds.
#pragma once

#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

namespace fastrack::fusion {

struct PositionStationaryParams {
  double t_stationary = 1.0;    ///< s (the thesis: 1 s; application dependent)
  double gyro_max_error = 0.03; ///< |ω| per axis, rad/s (choice)
  /// |a − mean a| per axis, m/s² (choice: about 5σ of a 3DM-GX2's noise).
  double accel_max_noise = 0.4;
  double position_max_error = 0.002; ///< |p − mean p| per axis, m (choice)
  double position_period_s = 0.01;   ///< the balancer's sample period, s
};

struct PositionStationaryState {
  bool stationary = false;
  bool imu_moving = false; ///< the latest IMU sample broke the IMU limits
  bool started = false;
  TimeNs quiet_since = 0; ///< start of the current quiet run
  Eigen::Vector3d accel_mean{0, 0, 0};
  long accel_count = 0;
  Eigen::Vector3d position_mean{0, 0, 0};
  long position_count = 0;
};

class PositionStationaryDetector {
public:
  explicit PositionStationaryDetector(const PositionStationaryParams& params = {})
      : params_(params) {}

  /// One IMU sample: specific force (m/s²) and the bias-corrected rate (rad/s), in
  /// one body frame. Returns stationary().
  bool update_imu(TimeNs t, const Eigen::Vector3d& accel, const Eigen::Vector3d& rate);
  /// One balancer position (fixed frame, m). Returns true when it broke the quiet run:
  /// the balancer saw the tool move.
  bool update_position(TimeNs t, const Eigen::Vector3d& p);

  bool stationary() const { return state_.stationary; }
  bool imu_moving() const { return state_.imu_moving; }
  /// Mean specific force of the current quiet run, m/s².
  const Eigen::Vector3d& mean_accel() const { return state_.accel_mean; }
  const PositionStationaryParams& params() const { return params_; }
  const PositionStationaryState& state() const { return state_; }
  void set_state(const PositionStationaryState& state) { state_ = state; }
  void reset_state() { state_ = {}; }

private:
  void break_quiet_run(TimeNs t);

  PositionStationaryParams params_;
  PositionStationaryState state_;
};

} // namespace fastrack::fusion
