// `fastrack replay`: one session folder played back on one clock — the IMU as a
// virtual 3DM-GX2 on a pty, the CAN frames onto a unix: bus, and (optionally) the
// operator's attempts against a simulated tool controller.
#pragma once

#include <fastrack/core/time.hpp>
#include <fastrack/replay/fault_plan.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace fastrack::replay {

struct SessionReplayParams {
  std::filesystem::path session;
  std::optional<std::filesystem::path> imu_link; ///< symlink to the pty slave
  std::optional<std::string> can;                ///< CAN endpoint, e.g. unix:/tmp/can.sock
  std::optional<std::string> tool;               ///< tcp://127.0.0.1:PORT: run a tool simulator
  std::optional<std::filesystem::path> tool_log; ///< its rundown log (JSON lines)
  /// What it reported, as a session's tool.log (wire.md §4) on the session's clock.
  std::optional<std::filesystem::path> session_tool_log;
  double speed = 1.0;
  double linger_s = 0.2;         ///< real time kept open after the last record (lets hosts read)
  std::vector<FaultSpec> faults; ///< injected on the replay clock
  /// The replay's clock starts when the host first asks the virtual GX2 for its stream
  /// (every device waits until then), so a host's start-up (its GX2 handshake) costs no
  /// session time — at ×N it would cost N times as much. Needs imu_link.
  bool clock_from_stream = false;
};

struct SessionReplaySummary {
  std::uint64_t packets_recorded = 0;
  std::uint64_t packets_sent = 0;
  std::uint64_t packets_not_due = 0; ///< fell due outside continuous mode
  std::uint64_t frames_recorded = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_dropped = 0; ///< the bus did not take them
  int attempts = 0;
  int rundowns = 0;
  int faults_applied = 0; ///< fault begins and ends that happened
  double session_s = 0.0;
  double wall_s = 0.0;
};

/// Runs until the session is done (or SIGINT/SIGTERM); writes a "ready" line to `log`
/// once the pty link and the bus connection exist, and one JSON line to `events` (and
/// to the tool log) for each fault as it begins and ends:
///   {"t":WALL,"event":"fault","kind":"imu-stop","phase":"begin"}
/// Throws on set-up errors (std::invalid_argument for a fault the replay cannot apply).
SessionReplaySummary run_session_replay(const SessionReplayParams& params, std::ostream& log,
                                        std::ostream& events);

} // namespace fastrack::replay
