#include <fastrack/config/station_model.hpp>

#include <numbers>

namespace fastrack::config {

namespace {

Eigen::Vector3d vector(const Vec3& v) {
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Eigen::Quaterniond quaternion(const Quat& q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized(); // scalar first
}

} // namespace

fusion::ImuCorrection to_imu_correction(const Station& station) {
  const CalibrationConfig& c = station.calibration;
  fusion::ImuCorrection out;
  out.accel_gain = vector(c.accel_gain);
  out.accel_bias = vector(c.accel_bias);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      out.accel_misalignment(i, j) = c.accel_misalignment[static_cast<std::size_t>(3 * i + j)];
    }
  }
  out.gyro_gain = vector(c.gyro_gain);
  out.gyro_bias = vector(c.gyro_bias);
  out.gyro_range = station.imu.gyro_range_dps * std::numbers::pi / 180.0;
  return out;
}

fusion::StationModel to_station_model(const Station& station) {
  fusion::StationModel model;
  model.gravity = station.gravity;
  model.tip_offset = vector(station.tool.tip_offset);
  model.imu_to_tool = quaternion(station.imu.mounting);
  model.lever_arm = vector(station.imu.lever_arm);
  model.imu_rate_hz = station.imu.rate_hz;
  model.gyro_range = station.imu.gyro_range_dps * std::numbers::pi / 180.0;
  model.imu_correction = to_imu_correction(station);
  model.position_max_error = station.balancer.max_error;
  model.position_period_s = station.balancer.sync_period_ms / 1000.0;
  if (station.tool.holder) {
    model.holder = fusion::HolderModel{vector(station.tool.holder->tip),
                                       quaternion(station.tool.holder->quaternion)};
  }
  model.bolts.reserve(station.bolts.size());
  for (const Bolt& bolt : station.bolts) {
    fusion::BoltModel out;
    out.id = bolt.id;
    out.position = vector(bolt.position);
    out.axis = vector(bolt.axis).normalized();
    out.radius = bolt.tolerance.radius;
    out.angle_deg = bolt.tolerance.angle_deg;
    model.bolts.push_back(std::move(out));
  }
  model.sequence = station.sequence_indices();
  return model;
}

std::unique_ptr<fusion::Tracker> make_station_tracker(const Station& station,
                                                      const std::string& name, int particles) {
  fusion::TrackerOptions options;
  options.particles = particles > 0 ? particles : station.tracker.particles;
  // The whole [tracker] section reaches the tracker (issue 10: seed and
  // use_magnetometer were parsed and then dropped).
  options.use_magnetometer = station.tracker.use_magnetometer;
  options.seed = station.tracker.seed;
  auto tracker = fusion::make_tracker(name.empty() ? station.tracker.name : name,
                                      to_station_model(station), options);
  fusion::TrackerInit init;
  if (station.tool.holder) {
    init.mode = fusion::InitMode::Holder;
  }
  tracker->reset(init);
  return tracker;
}

} // namespace fastrack::config
