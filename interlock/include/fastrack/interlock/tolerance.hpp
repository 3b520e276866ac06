// The tolerance shape of one bolt (architecture.md, "The interlock policy"):
// a sphere around the bolt, or a cylinder along the bolt axis, plus a cone of
// allowed tool axes around the bolt axis.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/core/vec3.hpp>

#include <cstdint>

namespace fastrack::interlock {

/// One bolt as the interlock sees it, derived once from a config::Bolt.
struct BoltTarget {
  Vec3 position;            ///< B, fixed frame, m
  Vec3 axis{0.0, 0.0, 1.0}; ///< unit bolt axis (the tool z-axis when fastening)
  config::ToleranceShape shape = config::ToleranceShape::Sphere;
  double radius = 0.012;    ///< m
  double half_length = 0.0; ///< m, cylinder only
  double cos_angle = 0.0;   ///< cos(angle_deg): the tool-axis limit as a dot product
  int pset = 0;
  std::int32_t torque_cnm = 0; ///< torque_nm × 100, rounded (wire.md §3: 0.01 N·m)
};

BoltTarget make_target(const config::Bolt& bolt);

/// Tip inside the position shape; `margin` (m) widens radius and half-length
/// (used as hysteresis when deciding that a visit has ended).
bool tip_inside(const BoltTarget& bolt, const Vec3& tip, double margin = 0.0);

/// Radius of the smallest sphere around the bolt that holds its position shape, m.
double bounding_radius(const BoltTarget& bolt);

/// Tool axis within the angle tolerance of the bolt axis (direction matters:
/// a tool pointing away from the bolt is not at it).
bool axis_within(const BoltTarget& bolt, const Vec3& tool_axis);

} // namespace fastrack::interlock
