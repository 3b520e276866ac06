// The rows of the station journal (controller/journal): one cycle per
// workpiece, one fastening per tool result, and the interlock's events.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fastrack::journal {

using TimeNs = std::int64_t; ///< the station's monotonic clock, ns (as fastrack::TimeNs)

enum class CycleState { Open, Complete, Aborted };
const char* to_string(CycleState s);

struct CycleRecord {
  std::int64_t id = 0;
  std::string station;
  std::vector<std::string> sequence; ///< bolt ids in order, as the cycle was started with
  TimeNs started = 0;
  std::optional<TimeNs> ended;
  CycleState state = CycleState::Open;
  std::optional<std::string> part_id; ///< the workpiece's id (schema 2), if one was given
};

struct FasteningRecord {
  std::int64_t cycle = 0;
  std::string bolt;       ///< bolt id
  int sequence_index = 0; ///< position in the cycle's sequence
  int attempt = 1;        ///< 1 for the first rundown at this position
  int pset = 0;
  std::int32_t torque_target_cnm = 0; ///< 0.01 N·m
  bool ok = false;
  std::int32_t final_torque_cnm = 0;  ///< 0.01 N·m
  std::int32_t final_angle_ddeg = 0;  ///< 0.1°
  std::array<double, 3> tip{0, 0, 0}; ///< tip estimate at the result, fixed frame, m
  std::string identified_by;          ///< how the bolt was identified: tracker name / method
  double confidence = 0.0;            ///< 0..1
  TimeNs time = 0;
  std::optional<std::string> tightening_id; ///< the controller's id of it (Open Protocol)

  bool operator==(const FasteningRecord&) const = default;
};

struct EventRecord {
  std::optional<std::int64_t> cycle; ///< the cycle it happened in, if any
  TimeNs time = 0;
  std::string kind;    ///< e.g. "Blocked" (interlock::to_string(EventKind))
  std::string bolt_at; ///< bolt id or empty
  std::string bolt_due;
  std::string message;

  bool operator==(const EventRecord&) const = default;
};

/// The last cycle that was started and never ended, with its OK fastenings and the
/// bolts a supervisor skipped.
struct OpenCycle {
  CycleRecord cycle;
  std::vector<FasteningRecord> ok; ///< the OK results, in the order recorded
  /// The cycle's BoltSkipped events, in the order recorded (bolt_due is the bolt skipped,
  /// the message says by whom).
  std::vector<EventRecord> skipped;

  /// Sequence positions with an OK result (for Interlock::resume_cycle).
  std::vector<int> ok_positions() const;
  /// Sequence positions skipped (for Interlock::resume_cycle).
  std::vector<int> skipped_positions() const;
  /// The first position of the sequence neither OK nor skipped
  /// (== sequence size when every bolt is done).
  int resume_position() const;
};

} // namespace fastrack::journal
