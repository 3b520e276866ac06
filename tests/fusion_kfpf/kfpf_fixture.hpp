// What the KF-PF tests share: a station for a synthetic motion, feeding its samples
// in time order, and a known start.
#pragma once

#include "synthetic_motion.hpp"

#include <fastrack/fusion/trackers/kfpf/tracker_kfpf.hpp>

namespace fastrack::test {

using fusion::InitMode;
using fusion::KfPf;
using fusion::StationModel;
using fusion::TrackerInit;

inline StationModel station_for(const SyntheticMotion& m) {
  StationModel s;
  s.gravity = m.gravity;
  s.tip_offset = {0.165, 0.0, -0.04};
  s.imu_rate_hz = m.imu_rate_hz;
  return s;
}

/// Feeds the samples in (from_s, until_s], positions before the IMU sample they precede.
inline void feed(KfPf& tracker, const SampleStream& samples, double until_s, double from_s = -1.0) {
  std::size_t j = 0;
  for (const auto& s : samples.imu) {
    if (seconds(s.t) > until_s) {
      break;
    }
    while (j < samples.positions.size() && samples.positions[j].t <= s.t) {
      const auto& p = samples.positions[j++];
      if (seconds(p.t) > from_s) {
        tracker.update_position(p);
      }
    }
    if (seconds(s.t) > from_s) {
      tracker.update_imu(s);
    }
  }
}

/// A known start at the motion's first pose, turned by `heading_offset` about the vertical.
inline TrackerInit known_start(const SyntheticMotion& m, double heading_offset = 0.0) {
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation =
      Eigen::AngleAxisd(heading_offset, Eigen::Vector3d::UnitZ()) * m.orientation(0.0);
  init.position = m.position(0.0);
  return init;
}

} // namespace fastrack::test
