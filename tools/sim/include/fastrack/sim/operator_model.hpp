// The operator: takes the tool from its holder, works through the scenario's
// steps (approach along the bolt axis, settle, rundown or blocked press, retract),
// and puts the tool back. Produces the labelled truth trajectory.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/sim/scenario.hpp>
#include <fastrack/sim/trajectory.hpp>

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace fastrack::sim {

struct PlannedSession {
  Trajectory trajectory;
  int attempts = 0;
  std::vector<std::string> fastened; ///< bolts with an OK result, in order
  std::vector<std::string> open;     ///< sequence bolts not fastened at the end
};

/// Tool orientation at a bolt: tool z-axis = bolt axis, the tool's x-axis (tracked
/// point -> tip) pointing away from the operator's standpoint, turned by `yaw` about z.
Eigen::Quaterniond orientation_at_bolt(const config::Bolt& bolt, const Vec3& standpoint,
                                       double yaw);

/// Validates the steps against the station (bolt ids, due bolts) and plans the
/// motion; throws config::ConfigError naming the scenario file, the step's line and key.
PlannedSession plan_session(const config::Station& station, const Scenario& scenario,
                            std::uint64_t seed);

} // namespace fastrack::sim
