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

/// One cycle as the interlock sees it: from the tool taken out of its holder
/// (or the session's start in the air) to its return.
struct CycleOutcome {
  int first_attempt = 0; ///< attempt number of its first attempt (0: none)
  int attempts = 0;
  std::vector<std::string> fastened; ///< bolts with an OK result, in order
  std::vector<std::string> open;     ///< sequence bolts not fastened when it ended
};

/// Why the operator is at a bolt, as the interlock's policy judges it.
enum class AttemptKind {
  Due,     ///< the due bolt: the tool must run
  Done,    ///< already OK in this cycle
  Ahead,   ///< later in the sequence
  Outside, ///< not in the sequence
};
const char* kind_name(AttemptKind kind);

struct PlannedAttempt {
  int attempt = 0; ///< the truth.csv `attempt`
  int cycle = 0;   ///< 1-based
  std::string bolt;
  AttemptKind kind = AttemptKind::Due;
  bool expect_enable = false; ///< kind == Due
  bool result_ok = false;     ///< the rundown's result (Due only)
  double t_start = 0.0;       ///< s: contact begins (first truth row of the attempt)
  double t_end = 0.0;         ///< s: contact ends
};

struct PlannedSession {
  Trajectory trajectory;
  int attempts = 0;
  std::vector<CycleOutcome> cycles;
  std::vector<PlannedAttempt> attempt_list;
  /// Every step the operator took, all cycles in a row (drawn ones, the rests in
  /// the holder and the returns to it included): one cycle of these steps plans
  /// the same session with the same seed.
  std::vector<ScenarioStep> steps;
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
