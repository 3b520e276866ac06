// Calibration of a session's stationary poses: both accelerometer models and the gyro bias.
#include <fastrack/calibrate/session_calibration.hpp>
#include <fastrack/session/session_reader.hpp>

#include <cstdio>
#include <stdexcept>
#include <string>

namespace fastrack::calibrate {

CalibrationReport calibrate_poses(const std::vector<fusion::CalibrationPose>& poses,
                                  double gravity) {
  CalibrationReport r;
  r.poses = poses;
  std::vector<Eigen::Vector3d> means;
  means.reserve(poses.size());
  for (const auto& p : poses) {
    means.push_back(p.mean_accel);
    r.gyro_bias += p.mean_gyro;
  }
  if (!poses.empty()) {
    // Rules 6-1..6-3 take the mean rate at rest; every stationary pose is rest.
    r.gyro_bias /= static_cast<double>(poses.size());
  }
  r.uncalibrated = fusion::calibration_residuals(means, fusion::AccelGainBias{}, gravity);
  if (poses.size() < 6) {
    r.problem = "found " + std::to_string(poses.size()) +
                " stationary poses; the six-parameter model needs 6 (hold each face still "
                "for 2 s, faces at least 2 degrees apart)";
    return r;
  }
  fusion::SixPoseCalibrationParams p6;
  p6.gravity = gravity;
  p6.tolerance = 1e-10;
  p6.max_poses = poses.size();
  fusion::SixPoseCalibrator six(p6);
  for (const auto& m : means) {
    six.add_pose(m);
  }
  try {
    r.six_result.solved = six.solve();
  } catch (const std::runtime_error& e) {
    r.problem = std::string("six-parameter model: ") + e.what();
    return r;
  }
  r.six = six.estimate();
  r.six_result.iterations = six.iterations();
  r.six_result.residuals = fusion::calibration_residuals(means, r.six, gravity);
  if (poses.size() < 9) {
    r.problem = "found " + std::to_string(poses.size()) +
                " stationary poses; the nine-parameter model needs 9";
    return r;
  }
  fusion::NineParamCalibrationParams p9;
  p9.gravity = gravity;
  p9.max_poses = poses.size();
  fusion::NineParamCalibrator nine(p9);
  for (const auto& m : means) {
    nine.add_pose(m);
  }
  r.nine_result.solved = nine.solve(fusion::AccelMisalignmentModel::from(r.six));
  r.nine = nine.estimate();
  r.nine_result.iterations = nine.iterations();
  r.nine_result.residuals = fusion::calibration_residuals(means, r.nine, gravity);
  return r;
}

CalibrationReport calibrate_session(const std::filesystem::path& dir,
                                    const SessionCalibrationOptions& options) {
  const session::SessionFiles files = session::locate(dir);
  session::SessionImuOptions imu_options;
  imu_options.wire_time = options.wire_time_ns;
  session::SessionImuStream imu(files.imu_log, imu_options);
  fusion::CalibrationPoseFinder finder(options.finder);
  ImuSample s;
  std::size_t samples = 0;
  while (imu.next(s)) {
    finder.update(s);
    ++samples;
  }
  finder.finish();
  CalibrationReport r = calibrate_poses(finder.poses(), options.gravity);
  r.samples = samples;
  return r;
}

config::CalibrationConfig to_config(const CalibrationReport& report,
                                    const config::CalibrationConfig& current) {
  config::CalibrationConfig c = current;
  if (report.nine_result.solved) {
    const Eigen::Vector3d gain = report.nine.gain();
    const Eigen::Matrix3d t = report.nine.misalignment();
    for (int i = 0; i < 3; ++i) {
      c.accel_gain[static_cast<std::size_t>(i)] = gain(i);
      c.accel_bias[static_cast<std::size_t>(i)] = report.nine.bias(i);
      for (int j = 0; j < 3; ++j) {
        c.accel_misalignment[static_cast<std::size_t>(3 * i + j)] = t(i, j);
      }
    }
  } else if (report.six_result.solved) {
    for (int i = 0; i < 3; ++i) {
      c.accel_gain[static_cast<std::size_t>(i)] = report.six.gain(i);
      c.accel_bias[static_cast<std::size_t>(i)] = report.six.bias(i);
    }
    c.accel_misalignment = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  }
  if (!report.poses.empty()) {
    for (int i = 0; i < 3; ++i) {
      c.gyro_bias[static_cast<std::size_t>(i)] = report.gyro_bias(i);
    }
  }
  return c;
}

void write_report(const CalibrationReport& r, std::ostream& out) {
  char line[256];
  out << "samples: " << r.samples << "\n";
  out << "stationary poses: " << r.poses.size() << "\n";
  for (std::size_t j = 0; j < r.poses.size(); ++j) {
    const auto& p = r.poses[j];
    std::snprintf(line, sizeof line,
                  "  pose %zu: %.3f..%.3f s, %zu samples, mean [%.5f %.5f %.5f]\n", j + 1,
                  seconds(p.t_begin), seconds(p.t_end), p.samples, p.mean_accel.x(),
                  p.mean_accel.y(), p.mean_accel.z());
    out << line;
  }
  auto residuals = [&](const char* name, const fusion::CalibrationResiduals& res) {
    std::snprintf(line, sizeof line, "%s residual |‖A‖−g|: rms %.5f m/s², max %.5f m/s²\n", name,
                  res.rms, res.max);
    out << line;
  };
  residuals("uncalibrated", r.uncalibrated);
  if (r.six_result.solved) {
    std::snprintf(line, sizeof line,
                  "six-parameter (Ch. 3): %d iterations, gain [%.6f %.6f %.6f], bias [%.6f %.6f "
                  "%.6f] m/s²\n",
                  r.six_result.iterations, r.six.gain.x(), r.six.gain.y(), r.six.gain.z(),
                  r.six.bias.x(), r.six.bias.y(), r.six.bias.z());
    out << line;
    residuals("six-parameter", r.six_result.residuals);
  }
  if (r.nine_result.solved) {
    const Eigen::Vector3d g = r.nine.gain();
    const Eigen::Matrix3d t = r.nine.misalignment();
    std::snprintf(line, sizeof line,
                  "nine-parameter: %d iterations, gain [%.6f %.6f %.6f], bias [%.6f %.6f %.6f] "
                  "m/s², misalignment [%.6f %.6f %.6f]\n",
                  r.nine_result.iterations, g.x(), g.y(), g.z(), r.nine.bias.x(), r.nine.bias.y(),
                  r.nine.bias.z(), t(0, 1), t(0, 2), t(1, 2));
    out << line;
    residuals("nine-parameter", r.nine_result.residuals);
  }
  std::snprintf(line, sizeof line, "gyro bias (mean at rest): [%.6f %.6f %.6f] rad/s\n",
                r.gyro_bias.x(), r.gyro_bias.y(), r.gyro_bias.z());
  out << line;
  if (r.problem) {
    out << "note: " << *r.problem << "\n";
  }
}

} // namespace fastrack::calibrate
