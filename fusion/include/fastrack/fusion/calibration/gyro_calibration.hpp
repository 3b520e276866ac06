// Gyro calibration: the bench method of Appendix B (the start-up bias of Rules
// 6-1..6-3 is calibration/initial_rest.hpp) (acceleration sensitivity GAS from two stationary
// poses, gain GG from one full turn on a reference block). Model (B-1): ω_meas = GG·ω + GB + GAS·A,
// per axis.
#pragma once

#include <fastrack/fusion/calibration/calibration_pose_finder.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

namespace fastrack::fusion {

/// GAS per axis (B-2): (ω_A1 − ω_A2)/(A1 − A2), with A the calibrated specific
/// force along that gyro's axis in the two poses (m/s²). Axes whose A hardly
/// differs (< min_delta) get 0: that pose pair cannot tell.
Eigen::Vector3d gyro_acceleration_sensitivity(const Eigen::Vector3d& accel_1,
                                              const Eigen::Vector3d& gyro_1,
                                              const Eigen::Vector3d& accel_2,
                                              const Eigen::Vector3d& gyro_2,
                                              double min_delta = 1.0);

/// GB = ω_stationary − GAS·A (App. B, after GAS is known), rad/s.
Eigen::Vector3d gyro_bias_from_pose(const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro,
                                    const Eigen::Vector3d& sensitivity);

struct GyroTurnParams {
  double turn_rad = 6.283185307179586;  ///< Θ: one full turn on the reference block (B-4)
  Eigen::Vector3d bias{0, 0, 0};        ///< GB, rad/s
  Eigen::Vector3d sensitivity{0, 0, 0}; ///< GAS, rad/s per m/s²
};

struct GyroTurnState {
  Eigen::Vector3d integral{0, 0, 0}; ///< ∫(ω_meas − GB − GAS·A) dt, rad (B-3)
  TimeNs t_last = 0;
  bool started = false;
};

/// Integrates one turn about one axis; GG = integral / Θ (B-5).
class GyroTurnGain {
public:
  explicit GyroTurnGain(const GyroTurnParams& params = {})
      : params_(params) {}

  /// `accel` is the calibrated specific force (m/s²) at the same instant.
  void update(TimeNs t, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel);
  /// GG for `axis` (0, 1, 2), taking the turn's sense from the integral's sign.
  double gain(int axis) const;
  const GyroTurnState& state() const { return state_; }
  void set_state(const GyroTurnState& state) { state_ = state; }
  void reset_state() { state_ = {}; }

private:
  GyroTurnParams params_;
  GyroTurnState state_;
};

} // namespace fastrack::fusion
