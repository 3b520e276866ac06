// What the interlock is told, besides the tracker's TrackState. Each input
// carries its own time; the interlock never reads a clock.
#pragma once

#include <fastrack/core/tool_command.hpp>

#include <cstdint>
#include <limits>

namespace fastrack::interlock {

inline constexpr TimeNs kNever = std::numeric_limits<TimeNs>::min();

/// Last-sample times of the three links (host clock). kNever = none yet.
struct LinkTimes {
  TimeNs imu = kNever;              ///< last IMU sample that reached the tracker
  TimeNs balancer = kNever;         ///< last balancer position
  TimeNs tool = kNever;             ///< last successful Modbus transaction with the tool controller
  std::uint64_t tool_exchanges = 0; ///< successful Modbus transactions so far (a counter)
  /// The balancer's CANopen error control says a node is lost (no heartbeat for the consumer
  /// time) or not operational: its positions must not be used, however fresh. Already
  /// debounced by the consumer time, so it faults at once (not after balancer_stale_ms).
  bool balancer_lost = false;
};

/// One poll of the tool controller's status (wire.md §3 STATUS_WORD, PSET_ACTIVE).
struct ToolStatus {
  TimeNs t = 0;
  bool ready = false;
  bool running = false;
  bool fault = false;
  int error_code = 0;
  int pset_active = -1; ///< PSET_ACTIVE; -1 = not read in this poll
  /// The controller reports its own enable state (ENABLED_ECHO): with it, "not running,
  /// not enabled" is the controller's word that the tool did not run.
  bool echo_known = false;
  bool enabled_echo = false;
};

/// The driver wrote the command's PSET_SELECT / TORQUE_TARGET / BOLT_INDEX and
/// read them back: the key says which command it wrote, the rest what it read.
struct PsetReadback {
  TimeNs t = 0;
  int sequence_index = -1;              ///< BOLT_INDEX written (ToolCommand::sequence_index)
  int pset = 0;                         ///< PSET_SELECT written (ToolCommand::pset)
  std::int32_t torque_cnm = 0;          ///< TORQUE_TARGET written (ToolCommand::torque_cnm)
  int pset_active = -1;                 ///< PSET_ACTIVE read back
  std::int32_t torque_readback_cnm = 0; ///< TORQUE_TARGET read back
};

/// A new result (RESULT_SEQ changed), as read from the input registers.
struct ToolResult {
  TimeNs t = 0;
  std::uint32_t result_seq = 0;
  bool ok = false;       ///< RESULT = 1
  int torque_status = 1; ///< 0 low / 1 OK / 2 high
  int angle_status = 1;
  std::int32_t final_torque_cnm = 0;
  std::int32_t final_angle_ddeg = 0;
  int pset = 0; ///< RESULT_PSET
};

enum class OperatorCommand {
  CycleStart,
  CycleStop,
  AlarmAcknowledge,
  FaultReset,
  /// The due bolt is left unfastened and the sequence goes on (a supervisor's decision,
  /// journalled as skipped). Refused, with no event, while a rundown runs.
  SkipBolt,
  SupervisorAcknowledge, ///< clears every alarm, the NOK limit included (needs a supervisor)
};

} // namespace fastrack::interlock
