// What the interlock tells the rest of the station: events (for the journal
// and the status page) and the reasons behind them. Flat value types, no
// strings, so producing them costs no allocation; describe() renders text.
#pragma once

#include <fastrack/core/track_state.hpp>

#include <cstdint>

namespace fastrack::interlock {

enum class EventKind {
  CycleStarted,
  CycleCompleted, ///< every bolt of the sequence OK
  CycleAborted,   ///< ended (holder or stop) with bolts not OK
  PsetRequested,  ///< the due bolt's Pset/torque is to be written and read back
  PsetConfirmed,  ///< readback matched
  Enabled,
  Disabled,        ///< `reason` says why
  RundownStarted,  ///< RUNNING seen while enabled at the due bolt
  FasteningResult, ///< `result` holds the tool controller's verdict
  Reworked,        ///< the rework (loosen) run after a NOK at `bolt_at`: `result` holds it
  Blocked,         ///< tip at `bolt_at`, which is not the due bolt `bolt_due`
  Alarm,           ///< `alarm` says which; latched until acknowledged
  AlarmAcknowledged,
  Fault,        ///< `fault` raised
  FaultCleared, ///< `fault` cleared
  BoltSkipped,  ///< a supervisor skipped the due bolt `bolt_due` (position `sequence_index`)
  LateWarning,  ///< a link's last sample is older than its limit once: `fault` says which
                ///< staleness fault a second late check would raise
  AnchorNeeded, ///< a resumed cycle waits for the tool to be re-seated (or the last done bolt)
  Anchored,     ///< the tracker was re-anchored after a resume
};

/// Why the tool is disabled (the first enabling condition that fails).
enum class DisableReason {
  None, ///< enabled
  NoCycle,
  Alarm,
  Fault,
  ToolNotReady,        ///< READY bit off
  PsetPending,         ///< Pset/torque of the due bolt not yet read back
  ResultHold,          ///< a result just ended a rundown; waits for the fastening motion to end
  NotAtDueBolt,        ///< tip outside the due bolt's tolerance shape
  AngleOutOfTolerance, ///< tip in the shape, tool axis outside the cone
  Ambiguous,           ///< a live hypothesis puts the tip elsewhere
  LeaveAfterNok,       ///< a NOK at the due bolt: the tip must leave it before the retry
  AnchorPending,       ///< resumed after a restart: re-seat the tool (or touch the last done bolt)
};

/// Faults, as bits of a mask. Which clear by themselves and which need a reset:
/// see Interlock (interlock.hpp).
enum class FaultKind : std::uint32_t {
  None = 0,
  ImuStale = 1u << 0,
  BalancerStale = 1u << 1,
  ToolLinkStale = 1u << 2,
  ToolLinkError =
      1u << 3, ///< the tool controller link failed (timeout, lost link; Modbus or Open Protocol)
  TrackerInvalid = 1u << 4,
  TrackerDiverged = 1u << 5, ///< tip_sigma above InterlockParams::max_tip_sigma_m
  ConfigMismatch = 1u << 6,  ///< PSET_ACTIVE / result Pset ≠ the requested one
  ToolFault = 1u << 7,       ///< the tool controller's FAULT bit
  ResultMissing = 1u << 8,   ///< RUNNING ended but no result within result_timeout_ms
  /// The tracker is not valid because its heading went unobserved (TrackState::
  /// heading_unobserved): raised instead of TrackerInvalid, so the reason is shown.
  HeadingUnobserved = 1u << 9,
};
inline constexpr int kFaultKinds = 10;
inline constexpr std::uint32_t bit(FaultKind f) {
  return static_cast<std::uint32_t>(f);
}

enum class AlarmKind {
  None,
  NokLimit,        ///< NOK more than nok_retries times at one bolt; a supervisor clears it
  Bypass,          ///< fastening detected by the IMU while the tool was disabled
  RunningDisabled, ///< RUNNING or a result while the tool was disabled
};

/// How a cycle started or ended.
enum class CycleSource { None, Holder, Command, Resume, Sequence };

/// The tool controller's verdict on one rundown, as attributed by the interlock.
struct ResultRecord {
  bool ok = false;      ///< accepted: tool said OK and the Pset was the requested one
  bool tool_ok = false; ///< what the tool controller said
  int pset = 0;         ///< RESULT_PSET
  int requested_pset = 0;
  std::int32_t torque_target_cnm = 0;
  std::int32_t final_torque_cnm = 0; ///< 0.01 N·m
  std::int32_t final_angle_ddeg = 0; ///< 0.1°
  int torque_status = 1;             ///< 0 low / 1 OK / 2 high
  int angle_status = 1;
  std::uint32_t result_seq = 0;
  int attempt = 0;         ///< 1 for the first rundown at this sequence position
  bool attributed = false; ///< false: the tool ran with no bolt enabled (alarm)
};

struct Event {
  EventKind kind = EventKind::Disabled;
  TimeNs t = 0;
  BoltIndex bolt_at = kNoBolt;  ///< where the tip is (Blocked, results), index into Station::bolts
  BoltIndex bolt_due = kNoBolt; ///< the due bolt of the sequence
  int sequence_index = -1;      ///< position of bolt_due in the sequence
  DisableReason reason = DisableReason::None;
  FaultKind fault = FaultKind::None;
  AlarmKind alarm = AlarmKind::None;
  CycleSource source = CycleSource::None;
  ResultRecord result;     ///< FasteningResult only
  Vec3 tip;                ///< tip estimate at the time
  double confidence = 0.0; ///< hypothesis weight share at the due bolt (1 = single)
};

const char* to_string(EventKind k);
const char* to_string(DisableReason r);
const char* to_string(FaultKind f);
const char* to_string(AlarmKind a);
const char* to_string(CycleSource s);

} // namespace fastrack::interlock
