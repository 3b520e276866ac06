#include <fastrack/interlock/tolerance.hpp>

#include <cmath>
#include <numbers>

namespace fastrack::interlock {

BoltTarget make_target(const config::Bolt& bolt) {
  BoltTarget t;
  t.position = Vec3(bolt.position[0], bolt.position[1], bolt.position[2]);
  const Vec3 axis(bolt.axis[0], bolt.axis[1], bolt.axis[2]);
  // The loader checks the axis is a unit vector; normalising again keeps the
  // projections below exact for a slightly off file value.
  const double length = axis.norm();
  t.axis = length > 0.0 ? (1.0 / length) * axis : Vec3(0.0, 0.0, 1.0);
  t.shape = bolt.tolerance.shape;
  t.radius = bolt.tolerance.radius;
  t.half_length = bolt.tolerance.half_length;
  t.cos_angle = std::cos(bolt.tolerance.angle_deg * std::numbers::pi / 180.0);
  t.pset = bolt.pset;
  t.torque_cnm = static_cast<std::int32_t>(std::lround(bolt.torque_nm * 100.0));
  return t;
}

bool tip_inside(const BoltTarget& bolt, const Vec3& tip, double margin) {
  const Vec3 d = tip - bolt.position;
  if (bolt.shape == config::ToleranceShape::Sphere) {
    return d.norm() <= bolt.radius + margin; // ‖tip − B‖ ≤ r
  }
  const double axial = d.dot(bolt.axis);
  const double radial = (d - axial * bolt.axis).norm();
  return radial <= bolt.radius + margin && std::abs(axial) <= bolt.half_length + margin;
}

double bounding_radius(const BoltTarget& bolt) {
  if (bolt.shape == config::ToleranceShape::Sphere) {
    return bolt.radius;
  }
  return std::hypot(bolt.radius, bolt.half_length);
}

bool axis_within(const BoltTarget& bolt, const Vec3& tool_axis) {
  const double n = tool_axis.norm();
  if (!(n > 0.0)) {
    return false; // no axis (or NaN): not at any bolt
  }
  // angle ≤ limit  ⇔  cos(angle) ≥ cos(limit), for angles in [0, π]
  return tool_axis.dot(bolt.axis) / n >= bolt.cos_angle;
}

} // namespace fastrack::interlock
