// A known tool motion and the IMU and balancer samples it would give, for the
// tracker tests: rest, then smooth hand-like translation and rotation.
#pragma once

#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace fastrack::test {

struct SyntheticMotion {
  double imu_rate_hz = 200.0;
  double rest_s = 2.0; ///< at rest first (bias second, tilt)
  double gravity = 9.81;
  double yaw0 = 0.7; ///< rad, initial heading
  Eigen::Vector3d p0{0.1, -0.3, 1.0};
  double translation = 3.0; ///< scale of the translation (up to 0.6 m, 1 m/s²)
  double rotation = 1.0;    ///< scale of the rotation
  Eigen::Vector3d gyro_bias{0.004, -0.003, 0.005};
  double gyro_noise = 0.002;      ///< rad/s per sample
  double accel_noise = 0.03;      ///< m/s² per sample
  double position_noise = 0.0005; ///< m

  /// 0 during the rest, rising smoothly to 1 over one second.
  double ramp(double t) const {
    const double x = std::clamp(t - rest_s, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
  }
  Eigen::Vector3d position(double t) const {
    const double s = ramp(t) * translation;
    const double u = t - rest_s;
    return p0 + s * Eigen::Vector3d(0.2 * std::sin(1.3 * u),
                                    0.15 * std::sin(1.7 * u + 0.5) - 0.15 * std::sin(0.5),
                                    0.1 * std::sin(0.9 * u));
  }
  Eigen::Quaterniond orientation(double t) const {
    const double s = ramp(t) * rotation;
    const double u = t - rest_s;
    const double roll = 0.05 + 0.4 * s * std::sin(0.7 * u);
    const double pitch = -0.03 + 0.3 * s * std::sin(1.1 * u);
    const double yaw = yaw0 + 0.8 * s * std::sin(0.5 * u);
    return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  }
  Eigen::Vector3d acceleration(double t) const {
    const double h = 1e-3;
    return (position(t + h) - 2.0 * position(t) + position(t - h)) / (h * h);
  }
  /// Body rate at t (central difference of the orientation).
  Eigen::Vector3d body_rate(double t) const {
    const double h = 1e-5;
    const Eigen::Quaterniond d = orientation(t - h).conjugate() * orientation(t + h);
    const Eigen::AngleAxisd aa(d);
    return aa.axis() * aa.angle() / (2.0 * h);
  }
  /// Noise-free specific force in the body frame.
  Eigen::Vector3d specific_force(double t) const {
    return orientation(t).conjugate() * (acceleration(t) + Eigen::Vector3d(0.0, 0.0, gravity));
  }
};

/// Time-ordered samples of a motion: IMU at imu_rate_hz, positions at 100 Hz.
struct SampleStream {
  std::vector<ImuSample> imu;
  std::vector<PositionSample> positions;
};

inline SampleStream make_samples(const SyntheticMotion& m, double duration_s, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto noise3 = [&](double s) { return Eigen::Vector3d(s * n01(rng), s * n01(rng), s * n01(rng)); };
  SampleStream out;
  const double dt = 1.0 / m.imu_rate_hz;
  for (int k = 1; k * dt <= duration_s; ++k) {
    const double t = k * dt;
    ImuSample s;
    s.t = from_seconds(t);
    // A rate gyro's sample is its mean over the interval: the mid-interval rate.
    s.gyro = m.body_rate(t - 0.5 * dt) + m.gyro_bias + noise3(m.gyro_noise);
    s.accel = m.specific_force(t) + noise3(m.accel_noise);
    s.seq = static_cast<std::uint64_t>(k);
    out.imu.push_back(s);
  }
  for (int k = 1; k * 0.01 <= duration_s; ++k) {
    PositionSample p;
    p.t = from_seconds(k * 0.01);
    p.p = m.position(k * 0.01) + noise3(m.position_noise);
    out.positions.push_back(p);
  }
  return out;
}

} // namespace fastrack::test
