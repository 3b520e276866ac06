// Synthetic samples around the thesis testbed's holder (config/stations/thesis_testbed.toml:
// tip [0.25, −0.30, 0.10], tilted 30° about the tool y-axis): a pose as a function of
// time, the IMU and balancer samples it gives, fed to a tracker in time order.
#pragma once

#include <fastrack/fusion/station_model.hpp>
#include <fastrack/fusion/tracker.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

namespace fastrack::test {

inline fusion::StationModel holder_station() {
  fusion::StationModel s;
  s.gravity = 9.8036;
  s.tip_offset = {0.160, 0.0, -0.040};
  s.imu_rate_hz = 100.0;
  fusion::HolderModel h;
  h.tip = {0.25, -0.30, 0.10};
  h.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 6.0, Eigen::Vector3d::UnitY()));
  s.holder = h;
  fusion::BoltModel b; // far from the holder, never reached
  b.id = "B1";
  b.position = {-0.40, -0.34, 0.0};
  s.bolts.push_back(b);
  s.sequence = {0};
  return s;
}

/// The tracked point seated in the holder, the tool turned by φ about its z-axis.
inline Eigen::Vector3d seated_point(const fusion::StationModel& s, double phi = 0.0) {
  const Eigen::Quaterniond q =
      s.holder->orientation * Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ());
  return s.holder->tip - q * s.tip_offset;
}

struct Pose {
  Eigen::Vector3d p{0, 0, 0};
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

/// Samples of a pose path at 100 Hz (IMU) and 100 Hz (balancer), with noise like the
/// simulator's defaults (gyro 0.05°/s, accel 1.5 mg per sample, balancer 0.3 mm).
class MotionFeed {
public:
  using Path = std::function<Pose(double)>;
  MotionFeed(Path path, double gravity, unsigned seed = 5)
      : path_(std::move(path))
      , gravity_(gravity)
      , rng_(seed) {}

  /// Feeds [t_, until) and calls `each` after every IMU sample.
  template <typename Each>
  void run(fusion::Tracker& tracker, double until, Each each) {
    const double dt = 0.01;
    for (; t_ + dt <= until + 1e-9; t_ += dt) {
      const double t = t_ + dt;
      PositionSample pos;
      pos.t = from_seconds(t);
      pos.p = path_(t).p + noise(0.0003);
      tracker.update_position(pos);
      ImuSample s;
      s.t = from_seconds(t);
      const Pose now = path_(t);
      const double h = 1e-3;
      const Eigen::Vector3d acc = (path_(t + h).p - 2.0 * now.p + path_(t - h).p) / (h * h);
      s.accel = now.q.conjugate() * (acc + Eigen::Vector3d(0, 0, gravity_)) + noise(0.0147);
      const Eigen::AngleAxisd d(path_(t - 0.5 * dt - h).q.conjugate() * path_(t - 0.5 * dt + h).q);
      s.gyro = d.axis() * d.angle() / (2.0 * h) + noise(0.05 * std::numbers::pi / 180.0);
      tracker.update_imu(s);
      each(t, tracker.state(), now);
    }
  }

private:
  Eigen::Vector3d noise(double sigma) {
    return {sigma * n01_(rng_), sigma * n01_(rng_), sigma * n01_(rng_)};
  }
  Path path_;
  double gravity_;
  double t_ = 0.0;
  std::mt19937 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
};

/// Minimum-jerk blend 0 → 1 over [t0, t0 + duration] (a smooth lift or approach).
inline double blend(double t, double t0, double duration) {
  const double x = std::clamp((t - t0) / duration, 0.0, 1.0);
  return x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
}

} // namespace fastrack::test
