// The workpiece of the tracker tests: two top bolts 0.25 m apart, a decoy 40 mm
// from the second (same axis), and a side bolt with a horizontal axis.
#pragma once

#include "synthetic_motion.hpp"

#include <fastrack/fusion/tracker.hpp>

#include <gtest/gtest.h>

namespace fastrack::fusion::test {

inline StationModel two_bolt_station() {
  StationModel s;
  s.gravity = 9.8036;
  s.tip_offset = {0.165, 0.0, -0.03};
  s.imu_rate_hz = 100.0;
  s.position_period_s = 0.01;
  s.position_max_error = 0.007;
  auto bolt = [](const char* id, Eigen::Vector3d p, Eigen::Vector3d axis) {
    BoltModel b;
    b.id = id;
    b.position = p;
    b.axis = axis.normalized();
    return b;
  };
  s.bolts = {bolt("B0", {-0.20, -0.34, 0.0}, {0, 0, 1}), bolt("B1", {0.05, -0.34, 0.0}, {0, 0, 1}),
             bolt("B2", {0.05, -0.30, 0.0}, {0, 0, 1}), bolt("B3", {0.30, -0.20, 0.10}, {1, 0, 0})};
  s.sequence = {0, 1, 3};
  return s;
}

/// Start at rest above the work, then fasten B0, B1 and B3, holding the tool on each
/// bolt for `settle` seconds first.
inline std::vector<Segment> three_fastenings(const StationModel& s, double settle = 0.3) {
  std::vector<Segment> script;
  script.push_back({Segment::Hold, 2.0, {}, -1});
  const std::array<std::pair<int, double>, 3> visits{
      {{0, 20 * kRadPerDeg}, {1, -15 * kRadPerDeg}, {3, 5 * kRadPerDeg}}};
  for (const auto& [bolt, yaw] : visits) {
    script.push_back(
        {Segment::Move, 2.2, pose_at_bolt(s, s.bolts[static_cast<std::size_t>(bolt)], yaw), -1});
    script.push_back({Segment::Hold, settle, {}, -1});
    script.push_back({Segment::Fasten, 1.0, {}, bolt});
    script.push_back({Segment::Hold, 0.3, {}, -1});
  }
  return script;
}

inline Pose start_pose() {
  Pose p;
  p.p = {0.0, -0.1, 0.35};
  p.q = Eigen::Quaterniond(Eigen::AngleAxisd(10 * kRadPerDeg, Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(-30 * kRadPerDeg, Eigen::Vector3d::UnitZ()));
  return p;
}

struct RunResult {
  std::vector<BoltEvent> events;
  std::vector<double> tip_error_before_fastening; ///< m, one per fastening in the script
  int stationary_samples = 0;
};

/// Feeds the run through the tracker (IMU and balancer interleaved by time) and
/// measures the tip error on the last sample before each fastening begins.
inline RunResult replay(Tracker& tracker, const SyntheticRun& run, const StationModel& s) {
  RunResult r;
  for (std::size_t k = 0; k < run.imu.size(); ++k) {
    tracker.update_imu(run.imu[k]);
    const bool next_fastens =
        k + 1 < run.truth.size() && run.truth[k + 1].fastening && !run.truth[k].fastening;
    if (next_fastens) {
      const Pose& truth = run.truth[k].pose;
      const Eigen::Vector3d tip = truth.p + truth.q * s.tip_offset;
      r.tip_error_before_fastening.push_back((tracker.state().tip - tip).norm());
    }
    r.stationary_samples += tracker.state().stationary ? 1 : 0;
    tracker.update_position(run.position[k]);
    tracker.take_events(r.events);
  }
  return r;
}

} // namespace fastrack::fusion::test
