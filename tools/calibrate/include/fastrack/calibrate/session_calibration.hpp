// Calibration of a recorded session (`fastrack calibrate --session DIR`): the
// stationary poses of imu.log, the six-parameter model of Ch. 3, the
// nine-parameter model with misalignment, their residuals, and the gyro bias.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/fusion/calibration/accel_calibration.hpp>
#include <fastrack/fusion/calibration/accel_calibration_misalignment.hpp>
#include <fastrack/fusion/calibration/calibration_pose_finder.hpp>

#include <filesystem>
#include <optional>
#include <ostream>
#include <vector>

namespace fastrack::calibrate {

struct SessionCalibrationOptions {
  double gravity = 9.8036;                      ///< g_l, m/s² (the station's)
  fusion::CalibrationPoseFinderParams finder{}; ///< pose detection (rate from the station)
  std::int64_t wire_time_ns = 0;                ///< GX2 packet wire time (see SessionImuOptions)
};

struct ModelResult {
  bool solved = false;
  int iterations = 0;
  fusion::CalibrationResiduals residuals{}; ///< |‖A‖ − g| over the poses, m/s²
};

struct CalibrationReport {
  std::size_t samples = 0;
  std::vector<fusion::CalibrationPose> poses;
  fusion::CalibrationResiduals uncalibrated{}; ///< the raw output's residuals
  fusion::AccelGainBias six{};
  ModelResult six_result{};
  fusion::AccelMisalignmentModel nine{};
  ModelResult nine_result{};
  Eigen::Vector3d gyro_bias{0, 0, 0}; ///< mean rate over the stationary poses, rad/s
  std::optional<std::string> problem; ///< why a model could not be fitted
};

/// Fits both models to poses already found.
CalibrationReport calibrate_poses(const std::vector<fusion::CalibrationPose>& poses,
                                  double gravity);
/// Reads imu.log of the session folder, finds the poses and fits. Throws on unreadable input.
CalibrationReport calibrate_session(const std::filesystem::path& dir,
                                    const SessionCalibrationOptions& options);

/// The [calibration] section for the report: the nine-parameter model when it was
/// fitted, else the six-parameter one; gyro gain kept from `current`. Convention:
/// A = T·((S − B)/G), T = accel_misalignment (unit diagonal).
config::CalibrationConfig to_config(const CalibrationReport& report,
                                    const config::CalibrationConfig& current);

void write_report(const CalibrationReport& report, std::ostream& out);

} // namespace fastrack::calibrate
