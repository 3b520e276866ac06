// The rigid-body state of the tool at one instant and what an IMU mounted on it
// senses (algorithms.md "Frames": C = tool->fixed, fixed Z up, accelerometers
// measure specific force).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fastrack::sim {

/// Pose of the tool and its derivatives. p, v, a: the tracked point (where the
/// balancer wire holds the tool) in the fixed frame; q: tool -> fixed; w, dw:
/// body angular rate and its derivative in the tool frame.
struct ToolMotion {
  Eigen::Vector3d p{0, 0, 0};
  Eigen::Vector3d v{0, 0, 0};
  Eigen::Vector3d a{0, 0, 0};
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w{0, 0, 0};
  Eigen::Vector3d dw{0, 0, 0};
};

/// Where and how the IMU sits on the tool (station [imu] mounting, lever_arm).
struct ImuMount {
  Eigen::Quaterniond imu_to_tool = Eigen::Quaterniond::Identity();
  Eigen::Vector3d lever_arm{0, 0, 0}; ///< m, IMU position in the tool frame from the tracked point
};

/// What an ideal IMU senses: specific force and body rate in the IMU frame,
/// and the IMU's own pose.
struct InertialTruth {
  Eigen::Vector3d specific_force{0, 0, 0};                         ///< m/s², IMU frame
  Eigen::Vector3d rate{0, 0, 0};                                   ///< rad/s, IMU frame
  Eigen::Vector3d position{0, 0, 0};                               ///< IMU point, fixed frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity(); ///< IMU -> fixed
};

/// Rigid-body kinematics at the lever arm r: p̈_imu = a + C·(ẇ×r + w×(w×r));
/// f = R_imu->fixedᵀ·(p̈_imu + [0 0 g]); rate = mountingᵀ·w.
InertialTruth inertial_truth(const ToolMotion& motion, const ImuMount& mount, double gravity);

} // namespace fastrack::sim
