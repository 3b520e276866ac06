// A tool moving between bolts, fastening at each: ground truth and the IMU and
// balancer samples it produces (gravity, body rates, the fastening vibration,
// the motor's field ripple, seeded noise). Gyro sample k is the mean rate over
// (t_{k−1}, t_k] and accelerometer sample k the mean specific force, so a
// strapdown integrator sees a consistent signal.
#pragma once

#include <fastrack/core/units.hpp>
#include <fastrack/fusion/station_model.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace fastrack::fusion::test {

inline constexpr double kPi = std::numbers::pi;

struct Pose {
  Eigen::Vector3d p{0, 0, 0};                            ///< tracked point
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity(); ///< tool -> fixed
};

struct Segment {
  enum Kind { Hold, Move, Fasten } kind = Hold;
  double duration = 1.0;
  Pose to{};     ///< Move: the end pose
  int bolt = -1; ///< Fasten: the bolt (for the truth record)
};

struct Truth {
  TimeNs t = 0;
  Pose pose{};
  bool fastening = false;
  int bolt = -1;
};

struct SyntheticRun {
  std::vector<ImuSample> imu;
  std::vector<PositionSample> position; ///< 5 ms after each IMU sample
  std::vector<Truth> truth;             ///< one per IMU sample
};

/// The pose that puts the tip on `bolt` with the tool z-axis along the bolt axis and
/// a turn `yaw` about it.
inline Pose pose_at_bolt(const StationModel& s, const BoltModel& bolt, double yaw) {
  const Eigen::Quaterniond align =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), bolt.axis.normalized());
  Pose pose;
  pose.q = (align * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())).normalized();
  pose.p = bolt.position - pose.q * s.tip_offset;
  return pose;
}

struct MotionOptions {
  double rate_hz = 100.0;
  double accel_noise = 0.02;                       ///< m/s²
  double gyro_noise = 0.002;                       ///< rad/s
  Eigen::Vector3d gyro_bias{0.004, -0.003, 0.002}; ///< rad/s, removed by Rules 6-1..6-3
  double position_noise = 0.0002;                  ///< m (encoder quantisation class)
  double vibration = 25.0; ///< fastening vibration amplitude along the tool axis, m/s²
  std::uint64_t seed = 1;
};

inline SyntheticRun simulate(const StationModel& station, const Pose& start,
                             const std::vector<Segment>& script, const MotionOptions& o = {}) {
  SyntheticRun run;
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> an(0.0, o.accel_noise);
  std::normal_distribution<double> gn(0.0, o.gyro_noise);
  std::normal_distribution<double> pn(0.0, o.position_noise);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double dt = 1.0 / o.rate_hz;
  const Eigen::Vector3d g(0, 0, station.gravity);
  const Eigen::Vector3d earth_field(0.2, 0.0, -0.45); // gauss, fixed frame

  // Sample poses on the IMU grid first, then differentiate.
  std::vector<Truth> poses;
  Pose current = start;
  for (const auto& seg : script) {
    const int n = static_cast<int>(std::lround(seg.duration * o.rate_hz));
    for (int i = 1; i <= n; ++i) {
      Truth tr;
      tr.pose = current;
      if (seg.kind == Segment::Move) {
        const double s = static_cast<double>(i) / n;
        const double m = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s); // minimum jerk
        tr.pose.p = current.p + m * (seg.to.p - current.p);
        tr.pose.q = current.q.slerp(m, seg.to.q).normalized();
      }
      tr.fastening = seg.kind == Segment::Fasten;
      tr.bolt = seg.bolt;
      poses.push_back(tr);
    }
    if (seg.kind == Segment::Move) {
      current = seg.to;
    }
  }
  Truth first;
  first.pose = start;
  poses.insert(poses.begin(), first); // t = 0

  Eigen::Vector3d v_prev(0, 0, 0);
  for (std::size_t k = 0; k < poses.size(); ++k) {
    Truth tr = poses[k];
    tr.t = from_seconds(static_cast<double>(k) * dt);
    const Truth& prev = poses[k == 0 ? 0 : k - 1];
    const Eigen::AngleAxisd step(prev.pose.q.conjugate() * tr.pose.q);
    const Eigen::Vector3d omega =
        k == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(step.axis() * step.angle() / dt);
    const Eigen::Vector3d v =
        k == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d((tr.pose.p - prev.pose.p) / dt);
    // Mean acceleration over the step, from the velocities either side of t_k.
    const Eigen::Vector3d v_next =
        k + 1 < poses.size() ? Eigen::Vector3d((poses[k + 1].pose.p - tr.pose.p) / dt) : v;
    const Eigen::Vector3d acc = (0.5 * (v + v_next) - 0.5 * (v_prev + v)) / dt;
    v_prev = v;

    ImuSample s;
    s.t = tr.t;
    s.arrival = tr.t + 2'000'000;
    s.seq = k;
    s.accel = tr.pose.q.conjugate() * (acc + g);
    s.gyro = omega + o.gyro_bias;
    s.mag = tr.pose.q.conjugate() * earth_field;
    s.has_mag = true;
    if (tr.fastening) {
      const double time = seconds(tr.t);
      s.accel += o.vibration * Eigen::Vector3d(0.15 * u(rng), 0.15 * u(rng),
                                               std::sin(2 * kPi * 37 * time) + 0.2 * u(rng));
      s.mag += Eigen::Vector3d(0.15 * std::sin(2 * kPi * 47 * time), 0, 0);
    }
    s.accel += Eigen::Vector3d(an(rng), an(rng), an(rng));
    s.gyro += Eigen::Vector3d(gn(rng), gn(rng), gn(rng));
    run.imu.push_back(s);

    PositionSample ps;
    ps.t = tr.t + 5'000'000; // half-way to the next IMU sample
    const Eigen::Vector3d p_next = k + 1 < poses.size() ? poses[k + 1].pose.p : tr.pose.p;
    ps.p = 0.5 * (tr.pose.p + p_next) + Eigen::Vector3d(pn(rng), pn(rng), pn(rng));
    run.position.push_back(ps);
    run.truth.push_back(tr);
  }
  return run;
}

} // namespace fastrack::fusion::test
