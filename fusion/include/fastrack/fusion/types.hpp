// The seam types (core/) as the estimation uses them: the same structs, and
// the conversions between their plain vectors and Eigen's, in which fusion/
// does its algebra.
#pragma once

#include <fastrack/core/samples.hpp>
#include <fastrack/core/time.hpp>
#include <fastrack/core/tool_command.hpp>
#include <fastrack/core/track_state.hpp>
#include <fastrack/core/vec3.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fastrack {

inline Eigen::Vector3d to_eigen(const Vec3& v) {
  return Eigen::Vector3d(v.x(), v.y(), v.z());
}
inline Eigen::Quaterniond to_eigen(const Quat& q) {
  return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
}
inline Vec3 to_vec3(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
inline Quat to_quat(const Eigen::Quaterniond& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}

/// A tracker's pose into its output: orientation q (tool -> fixed), tracked point p,
/// and what follows from them, the tip p + q·tip_offset and the tool's z-axis.
inline void set_pose(TrackState& out, const Eigen::Quaterniond& q, const Eigen::Vector3d& p,
                     const Eigen::Vector3d& tip_offset) {
  out.orientation = to_quat(q);
  out.position = to_vec3(p);
  out.tip = to_vec3(p + q * tip_offset);
  out.tool_axis = to_vec3(q * Eigen::Vector3d::UnitZ());
}

} // namespace fastrack
