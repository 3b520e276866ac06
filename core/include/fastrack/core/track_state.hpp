// What a tracker reports for each IMU sample, and the bolt hypotheses behind it
// (architecture.md, "Data types at the seams"; algorithms.md §3).
#pragma once

#include <fastrack/core/time.hpp>
#include <fastrack/core/vec3.hpp>

#include <vector>

namespace fastrack {

using BoltIndex = int; ///< index into Station::bolts; -1 = none
inline constexpr BoltIndex kNoBolt = -1;

/// One hypothesis of the multi-hypothesis bolt sequence.
struct BoltHypothesis {
  BoltIndex tip_bolt = kNoBolt;    ///< bolt this hypothesis puts the tip at now (kNoBolt if none)
  double weight = 0.0;             ///< share of particles / probability mass
  std::vector<BoltIndex> sequence; ///< bolts fastened so far under this hypothesis
};

/// Tracker output for one IMU sample.
struct TrackState {
  TimeNs t = 0;
  Quat orientation;              ///< tool -> fixed
  Vec3 position;                 ///< tracked point, fixed frame, m
  Vec3 tip;                      ///< tool tip, fixed frame, m
  Vec3 tool_axis{0.0, 0.0, 1.0}; ///< tool z-axis in the fixed frame
  double tip_sigma = 0.0;        ///< 1-sigma tip uncertainty, m
  bool stationary = false;
  bool fastening = false;
  bool in_holder = false;
  bool valid = false; ///< false until initialised or after divergence
  /// Not valid because nothing has observed the heading for a while: the tool turned
  /// about the tracked point with no translation (nor a magnetometer) to see it by.
  bool heading_unobserved = false;
  std::vector<BoltHypothesis> hypotheses;
};

} // namespace fastrack
