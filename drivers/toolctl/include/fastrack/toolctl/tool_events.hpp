// What the tool-controller driver reports, from its own thread, to whoever set the
// event handler (stationd posts each event onto its io_context).
#pragma once

#include <fastrack/core/track_state.hpp>

#include <cstdint>
#include <string>
#include <variant>

namespace fastrack::toolctl {

/// The link is up: connected, enable written off, RESULT_SEQ baseline read (Open Protocol:
/// 0001/0002 done, 0042 accepted, results subscribed).
struct ToolLinkUp {
  TimeNs t = 0;
  std::string endpoint;
  int connect_attempts = 0; ///< attempts it took since the link went down (1 = first try)
};

/// STATUS_WORD (and PSET_ACTIVE) changed, or was read for the first time on a new link.
struct ToolStatus {
  TimeNs t = 0;
  std::uint16_t word = 0;
  bool ready = false;
  bool running = false;
  bool last_ok = false;
  bool last_nok = false;
  bool fault = false;
  bool enabled_echo = false;
  int pset_active = 0;
  std::uint32_t result_seq = 0;
};

/// The TOOL_ENABLE coil was written. For enable = true, `sent_at - posted_at` is the
/// station's enable latency: from ToolController::post() to the request leaving the process.
struct ToolEnableSent {
  bool enable = false;
  TimeNs posted_at = 0;    ///< post() of the command that asked for it (0 if the driver's own)
  TimeNs sent_at = 0;      ///< just before the write request is sent
  TimeNs confirmed_at = 0; ///< the controller's reply received
  BoltIndex bolt = kNoBolt;
  int sequence_index = -1;
  int pset = 0;
  std::int32_t torque_cnm = 0;
};

/// PSET_SELECT / TORQUE_TARGET / BOLT_INDEX were written for a command and PSET_ACTIVE
/// matched the Pset: what was written and what was read back, for the interlock's
/// "written and confirmed before enable" (wire.md §3).
struct ToolPsetReadback {
  TimeNs t = 0;
  BoltIndex bolt = kNoBolt;
  int sequence_index = -1;              ///< BOLT_INDEX written
  int pset = 0;                         ///< PSET_SELECT written
  std::int32_t torque_cnm = 0;          ///< TORQUE_TARGET written
  int pset_active = 0;                  ///< PSET_ACTIVE read back
  std::int32_t torque_readback_cnm = 0; ///< TORQUE_TARGET read back
};

/// A rundown's result, read after a new RESULT_SEQ, enable off, RESULT_ACK pulsed.
struct ToolResult {
  TimeNs t = 0;
  BoltIndex bolt = kNoBolt; ///< the bolt that was enabled when it ran (kNoBolt if none)
  int sequence_index = -1;
  std::uint32_t result_seq = 0;
  bool ok = false;                   ///< RESULT 1
  int torque_status = 0;             ///< 0 low / 1 OK / 2 high
  int angle_status = 0;              ///< 0 low / 1 OK / 2 high
  std::int32_t final_torque_cnm = 0; ///< 0.01 N·m
  std::int32_t final_angle_ddeg = 0; ///< 0.1°
  int result_pset = 0;
  int error_code = 0;
  /// The controller's own id of the tightening (Open Protocol MID 0061 / 0065); empty when the
  /// protocol has none (Modbus).
  std::string tightening_id;
  bool caught_up = false; ///< fetched after a reconnect (MID 0064), not reported live
};

/// Any failure: Modbus error (with libmodbus' text and the register involved), a readback
/// mismatch, the controller dropping enable. After a fault the tool counts as disabled.
struct ToolFault {
  TimeNs t = 0;           ///< when the driver detected it
  TimeNs last_good = 0;   ///< the last successful exchange before it (0 = never)
  bool link_lost = false; ///< the connection was closed; a reconnect follows
  int error_number = 0;   ///< errno of the failed call (0 if not a Modbus error)
  std::string what;       ///< e.g. "read input 0..3 (STATUS_WORD..RESULT_SEQ) on tcp://…: …"
  /// The set-up does not match (Pset read back wrong, a Pset outside the map): latched
  /// until an operator reset, unlike a timeout or a lost link.
  bool config = false;
  std::uint64_t good_exchanges = 0; ///< the driver's good-exchange count when it happened
};

using ToolEvent =
    std::variant<ToolLinkUp, ToolStatus, ToolPsetReadback, ToolEnableSent, ToolResult, ToolFault>;

} // namespace fastrack::toolctl
