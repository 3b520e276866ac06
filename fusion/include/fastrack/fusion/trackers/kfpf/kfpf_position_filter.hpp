// The position Kalman filter of the KF-PF (§6.2, 6-6..6-9), per fixed axis,
// state [P V A], constant-acceleration model F = [[1 Δt Δt²/2][0 1 Δt][0 0 1]],
// white jerk as process noise, measurements the rotated specific force minus
// gravity (H = [0 0 1], every IMU sample) and the balancer position
// (H = [1 0 0], every SYNC). F, H, Q and R do not depend on the particle or the
// axis, so neither do the covariance and the gain: this one Riccati recursion
// serves every particle and axis, and each particle keeps only its means
// (architecture.md, "Performance shape").
#pragma once

#include <Eigen/Core>

namespace fastrack::fusion {

struct PositionFilterParams {
  double position_noise_m = 0.002; ///< 1σ of a balancer position, m
  double accel_noise_ms2 = 0.05;   ///< 1σ of the rotated specific force, m/s²
  double jerk_density = 20.0;      ///< white-jerk spectral density, m²/s⁵ (Q's scale)
  double initial_position_sigma_m = 0.01;
  double initial_velocity_sigma_ms = 0.05;
  double initial_accel_sigma_ms2 = 0.5;
};

/// Gain of one measurement update: the state correction per unit innovation.
using PositionGain = Eigen::Vector3d;

class SharedRiccati {
public:
  SharedRiccati() { reset(); }
  explicit SharedRiccati(const PositionFilterParams& params)
      : params_(params) {
    reset();
  }

  void set_params(const PositionFilterParams& params) {
    params_ = params;
    reset();
  }
  const PositionFilterParams& params() const { return params_; }
  void reset();

  /// Σ ← F Σ Fᵀ + Q(Δt).
  void predict(double dt);
  /// Measurement of P; returns the gain and applies Σ ← (I − K H) Σ.
  PositionGain update_position();
  /// Measurement of A.
  PositionGain update_acceleration();

  const Eigen::Matrix3d& covariance() const { return sigma_; }

private:
  PositionGain update(int row, double variance);
  PositionFilterParams params_;
  Eigen::Matrix3d sigma_ = Eigen::Matrix3d::Zero();
};

/// F and Q(Δt) of the constant-acceleration model (also used by the naive form).
Eigen::Matrix3d position_transition(double dt);
Eigen::Matrix3d position_process_noise(double dt, double jerk_density);

} // namespace fastrack::fusion
