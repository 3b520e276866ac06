// Quaternion and frame utilities shared by the trackers and the evaluation
// (algorithms.md, "Frames"): unit quaternions tool -> fixed, scalar first,
// q̇ = ½ q ⊗ [0, ω]; fixed frame Z up.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fastrack::fusion {

/// q ⊗ exp(½ ω dt): one exact step of q̇ = ½ q ⊗ [0, ω] for a rate ω (body frame,
/// rad/s) held constant over dt.
Eigen::Quaterniond integrate_body_rate(const Eigen::Quaterniond& q, const Eigen::Vector3d& omega,
                                       double dt);

/// Rotation by the vector `rotation` (axis · angle, rad) as a unit quaternion.
Eigen::Quaterniond rotation_vector_to_quaternion(const Eigen::Vector3d& rotation);

/// Roll and pitch from a mean specific force at rest (the thesis' tilt estimate,
/// §6.3.2, the formula before 6-19), combined with the given yaw (6-19):
/// q = Rz(yaw)·Ry(pitch)·Rx(roll), so that q·a_mean points along +Z.
Eigen::Quaterniond tilt_and_yaw(const Eigen::Vector3d& mean_specific_force, double yaw);

/// BROAD's error measures (Laidig et al. 2021) for the error quaternion
/// e = q_est ⊗ conj(q_ref), both tool -> fixed, in radians.
struct OrientationError {
  double total = 0.0;       ///< 2·acos|w|
  double heading = 0.0;     ///< 2·atan|z/w|: the part about the fixed vertical
  double inclination = 0.0; ///< 2·acos√(w²+z²): the remaining tilt part
};
OrientationError orientation_error(const Eigen::Quaterniond& q_est,
                                   const Eigen::Quaterniond& q_ref);

/// Orientation of the tool at a bolt (§5.3.4, 5-19): the tool z-axis is the bolt
/// axis O, the tip L = [Lx 0 Lz] lies on the bolt B, the tracked point at P.
/// x = (B − P − Lz·O)/‖·‖, y = z × x, orthonormalised. When Lx is ~0 the x-axis is
/// not defined by the geometry: `fallback` supplies it (projected onto the plane ⟂ O).
Eigen::Quaterniond orientation_at_bolt(const Eigen::Vector3d& tracked_point,
                                       const Eigen::Vector3d& bolt, const Eigen::Vector3d& axis,
                                       const Eigen::Vector3d& tip_offset,
                                       const Eigen::Quaterniond& fallback);

} // namespace fastrack::fusion
