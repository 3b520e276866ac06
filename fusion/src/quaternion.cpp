// Quaternion utilities (quaternion.hpp).
#include <fastrack/fusion/quaternion.hpp>

#include <algorithm>
#include <cmath>

namespace fastrack::fusion {

Eigen::Quaterniond rotation_vector_to_quaternion(const Eigen::Vector3d& rotation) {
  const double angle = rotation.norm();
  if (angle < 1e-12) {
    // Second-order small-angle form keeps the step exact to rounding.
    return Eigen::Quaterniond(1.0, 0.5 * rotation.x(), 0.5 * rotation.y(), 0.5 * rotation.z())
        .normalized();
  }
  const double half = 0.5 * angle;
  const double s = std::sin(half) / angle;
  return {std::cos(half), s * rotation.x(), s * rotation.y(), s * rotation.z()};
}

Eigen::Quaterniond integrate_body_rate(const Eigen::Quaterniond& q, const Eigen::Vector3d& omega,
                                       double dt) {
  return (q * rotation_vector_to_quaternion(omega * dt)).normalized();
}

Eigen::Quaterniond tilt_and_yaw(const Eigen::Vector3d& f, double yaw) {
  // At rest C·f = [0 0 g]: roll = atan2(fy, fz), pitch = atan2(−fx, √(fy²+fz²)).
  const double roll = std::atan2(f.y(), f.z());
  const double pitch = std::atan2(-f.x(), std::hypot(f.y(), f.z()));
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return q.normalized();
}

OrientationError orientation_error(const Eigen::Quaterniond& q_est,
                                   const Eigen::Quaterniond& q_ref) {
  const Eigen::Quaterniond e = q_est * q_ref.conjugate();
  const double w = std::abs(e.w());
  OrientationError out;
  out.total = 2.0 * std::acos(std::min(1.0, w));
  out.heading = 2.0 * std::atan(std::abs(e.z()) / std::max(w, 1e-300));
  out.inclination = 2.0 * std::acos(std::min(1.0, std::sqrt(e.w() * e.w() + e.z() * e.z())));
  return out;
}

Eigen::Quaterniond orientation_at_bolt(const Eigen::Vector3d& tracked_point,
                                       const Eigen::Vector3d& bolt, const Eigen::Vector3d& axis,
                                       const Eigen::Vector3d& tip_offset,
                                       const Eigen::Quaterniond& fallback) {
  const Eigen::Vector3d z = axis.normalized();
  // (5-19) x column from the tip constraint, normalised by L'x rather than Lx.
  Eigen::Vector3d x = bolt - tracked_point - tip_offset.z() * z;
  x -= x.dot(z) * z;
  if (x.norm() < 1e-6 || std::abs(tip_offset.x()) < 1e-6) {
    x = fallback * Eigen::Vector3d::UnitX();
    x -= x.dot(z) * z;
  }
  if (tip_offset.x() < 0.0) {
    x = -x;
  }
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d c;
  c.col(0) = x;
  c.col(1) = y;
  c.col(2) = z;
  return Eigen::Quaterniond(c).normalized();
}

} // namespace fastrack::fusion
