// What the estimators know of the station: gravity, tool geometry, the
// workpiece's bolts and the sequence. Built from a config::Station by
// config/station_model (fusion itself reads no files).
#pragma once

#include <fastrack/fusion/calibration/imu_correction.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

namespace fastrack::fusion {

struct BoltModel {
  std::string id;
  Eigen::Vector3d position{0, 0, 0}; ///< B_n, fixed frame, m
  Eigen::Vector3d axis{0, 0, 1};     ///< O_n, unit, fixed frame (tool z-axis when fastening)
  double radius = 0.012;             ///< tolerance radius, m
  double angle_deg = 10.0;           ///< tolerance on the tool axis
};

struct HolderModel {
  Eigen::Vector3d tip{0, 0, 0};
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity(); ///< tool -> fixed
};

struct StationModel {
  double gravity = 9.8036;                 ///< g_l, m/s²
  Eigen::Vector3d tip_offset{0.165, 0, 0}; ///< L: tracked point -> tip, tool frame
  Eigen::Quaterniond imu_to_tool = Eigen::Quaterniond::Identity(); ///< IMU mounting
  Eigen::Vector3d lever_arm{0, 0, 0}; ///< IMU position from the tracked point, tool frame
  double imu_rate_hz = 100.0;
  /// Gyro measurement range, rad/s per axis: ±300 °/s, the standard 3DM-GX2
  /// (MicroStrain's data sheet also lists ±75 and ±1200 °/s parts). A reading at
  /// the range is clipped: the true rate is at least that (thesis Table 6-4).
  double gyro_range = 300.0 * 3.14159265358979323846 / 180.0;
  /// [calibration]: every tracker from make_tracker sees the samples through it.
  ImuCorrection imu_correction;
  double position_max_error = 0.007; ///< MPSE, m (balancer worst case)
  double position_period_s = 0.01;   ///< balancer SYNC period
  std::optional<HolderModel> holder;
  std::vector<BoltModel> bolts;
  std::vector<int> sequence; ///< indices into bolts
};

} // namespace fastrack::fusion
