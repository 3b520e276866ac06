#include <fastrack/sim/tool_motion.hpp>

namespace fastrack::sim {

InertialTruth inertial_truth(const ToolMotion& motion, const ImuMount& mount, double gravity) {
  const Eigen::Matrix3d c = motion.q.toRotationMatrix();
  const Eigen::Vector3d& r = mount.lever_arm;
  // Acceleration of a point fixed on a rotating body, expressed in the body frame.
  const Eigen::Vector3d relative = motion.dw.cross(r) + motion.w.cross(motion.w.cross(r));
  const Eigen::Vector3d accel_fixed = motion.a + c * relative;
  const Eigen::Vector3d force_tool = c.transpose() * (accel_fixed + Eigen::Vector3d(0, 0, gravity));
  const Eigen::Matrix3d tool_from_imu = mount.imu_to_tool.toRotationMatrix();

  InertialTruth out;
  out.specific_force = tool_from_imu.transpose() * force_tool;
  out.rate = tool_from_imu.transpose() * motion.w;
  out.position = motion.p + c * r;
  out.orientation = (motion.q * mount.imu_to_tool).normalized();
  return out;
}

} // namespace fastrack::sim
