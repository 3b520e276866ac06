// The interlock: the station's sequence policy as a pure state machine
// (architecture.md, "The interlock policy"). It turns tracker output, link
// health, tool-controller feedback and operator commands into one ToolCommand
// and a list of events. No I/O, no clock (every input carries its time), no
// allocation per update once constructed.
//
// The tool is enabled only when, at the same time: a cycle is active; no alarm
// is latched and no fault is active; the tool controller is READY; the due
// bolt's Pset/torque were written and read back; the previous result's
// fastening motion has ended; the tip lies in the due bolt's tolerance shape
// with the tool axis in its cone; and every live hypothesis puts the tip at the
// due bolt. The first condition that fails is the DisableReason.
//
// A rundown (RUNNING seen while enabled) keeps the tool enabled until its
// result, whatever the tip does. Faults during a rundown:
//   - tool link error, tool link stale, tool FAULT bit, Pset mismatch: end it at
//     once (we cannot see or trust the tool controller any more);
//   - IMU/balancer stale, tracker invalid or diverged: do not cut it. The
//     position was verified when it started, and cutting a started rundown
//     leaves a half-tightened joint; the fault is raised at once and keeps the
//     tool disabled after the result.
// Fault recovery:
//   - clear by themselves when the condition clears: ImuStale, BalancerStale,
//     ToolLinkStale, TrackerInvalid, HeadingUnobserved, TrackerDiverged;
//   - ToolLinkError (a timeout, a lost link) clears by itself after
//     modbus_clear_exchanges good exchanges since the last error, or with a reset after
//     one good exchange;
//   - need the condition cleared and then FaultReset: ToolFault (FAULT bit off),
//     ConfigMismatch and ResultMissing (cleared by the reset itself).
//   A tool link error or a Pset mismatch also drops the Pset confirmation: the
//   tool is enabled again only after a fresh readback of the due bolt.
// Staleness is debounced and judged in processing time: only the periodic check
// (update_links, the watchdog timer) finds a link late. Late at one check is a LateWarning
// (the loop may just not have read what has arrived); the fault needs a later periodic
// check, at least stale_confirm_ms after the warning, that still finds it late with no
// fresh sample between. Other updates only clear (a fresh sample); one late arrival, or a
// backlog read after a stall, never raises a staleness fault.
// Visits: Blocked is emitted once per visit at a bolt that is not due. A visit lasts
// until the tip has left the bolt: departure_ms of valid samples outside its shape
// (+ visit_exit_margin_m) with no fastening motion. Invalid samples (an IMU fault, the
// tracker re-anchoring) and an estimate that swings out and back (a rundown's or an
// attempt's vibration, a bolt identification's correction) are not a leaving, so the
// decision does not depend on how the samples were timed (a replay at xN gives the same
// Blocked events). The bolt whose OK just came is the visit that fastened it, likewise.
//
// Hysteresis: enable, once given at the due bolt, holds until the tip is outside
// enable_exit_factor × its shape, or outside the shape proper (or the angle, or
// unambiguous) for enable_exit_dwell_ms; it is given only inside the shape itself.
//
// NOK: the tool stays disabled after a NOK until the tip has left the bolt
// (nok_departure_ms outside it); the return is the retry, counted against nok_retries.
// With a rework_pset configured it stays disabled instead until that Pset is selected and
// read back; the tool is then enabled at the same bolt for the rework (loosen) run, a
// Reworked event (tried again while that run is NOK), and then the bolt's own Pset comes
// back for the retry. Past nok_retries the NokLimit alarm needs SupervisorAcknowledge,
// which also gives the bolt fresh retries.
//
// Alarms (Bypass, RunningDisabled) latch until AlarmAcknowledge. Holder: lifting the tool
// starts a cycle; seating it ends one, unless the cycle has seen neither a lift nor an
// enable (a cycle started by command, or resumed, with the tool already seated is not
// ended by the seat being recognised). Resume after a restart: the tracker knows nothing
// of the pose; the cycle waits (AnchorPending) until the tool is seated in its holder or
// the caller reports a bolt identified by the tracker (anchor_at_bolt(); the operator is
// asked for the last done).
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/core/tool_command.hpp>
#include <fastrack/interlock/events.hpp>
#include <fastrack/interlock/inputs.hpp>
#include <fastrack/interlock/tolerance.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace fastrack::interlock {

struct InterlockParams {
  config::InterlockConfig config;       ///< staleness limits and retries from the station file
  double max_tip_sigma_m = 0.02;        ///< tracker diverged above this 1-σ tip uncertainty, m
  double live_hypothesis_weight = 1e-3; ///< hypotheses at or below this weight are dead
  double visit_exit_margin_m = 0.003;   ///< a visit at a bolt ends this far outside its shape, m
  /// A link found late at one check faults only if still late at a check this much later.
  double stale_confirm_ms = 10.0;
  /// After an OK, the tip has left the bolt just fastened only once it has been
  /// outside that bolt's shape (+ visit_exit_margin_m) this long with no fastening
  /// motion; until then a visit there is the same visit, not a Blocked try. (The
  /// tracked tip swings out and back as a rundown's vibration ends.)
  double departure_ms = 600.0;
  /// After a NOK the tip has left the bolt once it has been outside its shape
  /// (+ visit_exit_margin_m) this long with no fastening motion: the return is the retry.
  double nok_departure_ms = 200.0;
  double disable_grace_ms = 300.0;   ///< RUNNING or an IMU fastening this soon after enable
                                     ///< dropped is the end of the enabled rundown, not a bypass
  double result_timeout_ms = 2000.0; ///< RUNNING off without a result for this long: fault
  /// The IMU's fastening detector confirms a rundown only after its window of
  /// vibration (and the host's scheduling): a short rundown can end, result and all,
  /// before it says so. A fastening it reports this soon after a result of a rundown
  /// we enabled is that rundown, not a bypass (measured on the 12-bolt acceptance:
  /// 0.1..0.35 s after a 0.3 s rundown's result; 1 s leaves room for a loaded host).
  double fastening_lag_ms = 1000.0;
};

/// Everything a status page shows.
struct InterlockStatus {
  bool cycle_active = false;
  int sequence_index = -1; ///< due position in the sequence, -1 without a cycle
  BoltIndex due_bolt = kNoBolt;
  int bolts_done = 0;
  int sequence_length = 0;
  bool enabled = false;
  DisableReason reason = DisableReason::NoCycle;
  bool rundown = false;
  bool pset_confirmed = false;
  int nok_count = 0; ///< NOK results at the due bolt since it became due (or ack)
  int retries_left = 0;
  std::uint32_t faults = 0; ///< FaultKind bits
  AlarmKind alarm = AlarmKind::None;
  BoltIndex bolt_at = kNoBolt; ///< bolt whose shape holds the tip (visit), or none
};

class Interlock {
public:
  /// Copies what it needs of `station`; throws std::invalid_argument if the
  /// sequence names a bolt the station does not have.
  Interlock(const config::Station& station, const InterlockParams& params);
  /// Params from station.interlock, the rest at their defaults.
  explicit Interlock(const config::Station& station);

  // Each update returns the events it produced; the span is valid until the next update.

  /// One tracker output; `links` are the links' last-sample times at `now`.
  std::span<const Event> update_track(const TrackState& track, TimeNs now, const LinkTimes& links);
  /// Periodic check (the watchdog timer), `now` in processing time: staleness (the only update
  /// that raises it) and result timeout even when no sample comes.
  std::span<const Event> update_links(TimeNs now, const LinkTimes& links);
  /// Tool-controller inputs; each also counts as a successful transaction at its time.
  std::span<const Event> update_tool_status(const ToolStatus& status);
  std::span<const Event> update_pset_readback(const PsetReadback& readback);
  std::span<const Event> update_tool_result(const ToolResult& result);
  /// A failed exchange with the tool controller (Modbus or Open Protocol: timeout,
  /// exception, connection lost): a ToolLinkError.
  /// `good_exchanges`: the driver's good-exchange count at the error (0: the last known).
  std::span<const Event> update_tool_error(TimeNs t, int code, std::uint64_t good_exchanges = 0);
  std::span<const Event> update_command(OperatorCommand command, TimeNs t);
  /// A bolt identified (tracker BoltEvent) at `bolt`: anchors a resumed cycle (the
  /// tracker re-anchors its pose at an identified bolt; the operator is asked for the
  /// last bolt done, where the touch is not a Blocked try).
  std::span<const Event> anchor_at_bolt(TimeNs t, BoltIndex bolt);
  /// A configuration error reported by the driver (Pset read-back wrong, map error).
  std::span<const Event> update_config_error(TimeNs t);
  /// Starts a cycle with the sequence positions in `ok_positions` already OK and those in
  /// `skipped_positions` skipped (journal recovery); the due bolt is the first position
  /// neither. Ends an active cycle first. Positions outside the sequence are ignored.
  /// `due_nok_count`: the NOK results already recorded at that due position (a restart
  /// does not give the operator fresh retries; above nok_retries the NOK limit is raised
  /// again).
  std::span<const Event> resume_cycle(TimeNs t, std::span<const int> ok_positions,
                                      std::span<const int> skipped_positions = {},
                                      int due_nok_count = 0);

  const ToolCommand& command() const { return command_; }
  InterlockStatus status() const;
  /// Per sequence position: kOk when that bolt is OK in the current cycle, kSkipped when a
  /// supervisor skipped it, 0 while it is still to be fastened.
  std::span<const std::uint8_t> done() const { return done_; }
  static constexpr std::uint8_t kOk = 1;
  static constexpr std::uint8_t kSkipped = 2;
  /// Events that did not fit in one update's buffer (should stay 0).
  std::size_t dropped_events() const { return dropped_; }
  const std::vector<BoltTarget>& targets() const { return targets_; }
  const std::vector<BoltIndex>& sequence() const { return sequence_; }

private:
  static constexpr std::size_t kMaxEventsPerUpdate = 32;

  void begin(TimeNs t);
  std::span<const Event> finish();
  Event& emit(EventKind kind);
  void evaluate();
  DisableReason first_failing();
  DisableReason placement(double margin) const;
  void apply(DisableReason reason);
  void refresh_link_faults();
  void check_link(FaultKind f, TimeNs last, TimeNs limit, TimeNs& late_at);
  void raise(FaultKind f);
  void clear(FaultKind f);
  bool has(FaultKind f) const { return (faults_ & bit(f)) != 0; }
  void raise_alarm(AlarmKind a);
  void start_cycle(CycleSource source);
  void end_cycle(CycleSource source);
  void advance();
  void request_pset();
  void end_rundown();
  void update_visit();
  /// Whether the tip has left `bolt`: outside its shape (+ visit_exit_margin_m) with no
  /// fastening motion for `dwell` of valid samples, timed from `outside_since`.
  bool has_left(BoltIndex bolt, bool fastening, TimeNs dwell, TimeNs& outside_since) const;
  void update_departure(bool fastening);
  void update_nok_hold(bool fastening);
  void merge_links(const LinkTimes& links);
  bool in_disable_grace() const;
  BoltIndex due_bolt() const;
  bool unambiguous_at(BoltIndex bolt) const;

  // Derived once (VQF-style coefficients).
  InterlockParams params_;
  std::vector<BoltTarget> targets_; ///< per Station::bolts index
  std::vector<BoltIndex> sequence_; ///< per sequence position
  TimeNs imu_stale_ns_ = 0;
  TimeNs balancer_stale_ns_ = 0;
  TimeNs tool_stale_ns_ = 0;
  TimeNs grace_ns_ = 0;
  TimeNs result_timeout_ns_ = 0;
  TimeNs departure_ns_ = 0;
  TimeNs fastening_lag_ns_ = 0;
  TimeNs stale_confirm_ns_ = 0;
  TimeNs exit_dwell_ns_ = 0;
  /// Per bolt: (enable_exit_factor − 1) × its radius, capped at half the gap to the
  /// nearest other bolt's shape (so the widened shape never reaches another's).
  std::vector<double> exit_margin_m_;
  TimeNs imu_late_at_ = kNever; ///< first check that found the link late (warning)
  TimeNs balancer_late_at_ = kNever;
  TimeNs tool_late_at_ = kNever;
  bool periodic_check_ = false;   ///< inside update_links: the only update that judges lateness
  TimeNs outside_since_ = kNever; ///< enabled, tip outside the shape proper since
  std::uint64_t modbus_error_exchanges_ = 0; ///< LinkTimes::tool_exchanges at the error
  bool left_holder_ = false;                 ///< the tool was lifted (or enabled) during this cycle
  bool anchor_pending_ = false; ///< resumed: waiting for the holder or the last done bolt
  BoltIndex last_done_bolt_ = kNoBolt;
  bool nok_hold_ = false;       ///< NOK: disabled until the tip has left the bolt
  bool rework_pending_ = false; ///< NOK with rework_pset: the loosen run comes first
  TimeNs nok_outside_since_ = kNever;
  TimeNs nok_departure_ns_ = 0;

  // Cycle.
  bool cycle_active_ = false;
  int position_ = -1; ///< due sequence position
  std::vector<std::uint8_t> done_;
  int nok_count_ = 0;

  // Tool controller.
  bool pset_confirmed_ = false;
  bool tool_ready_ = false;
  bool tool_running_ = false;
  bool tool_echo_known_ = false;   ///< the last status carried ENABLED_ECHO...
  bool tool_enabled_echo_ = false; ///< ...and this was it
  TimeNs tool_status_at_ = kNever; ///< when the last status came
  bool tool_fault_bit_ = false;
  bool rundown_ = false;
  TimeNs running_fell_at_ = kNever;
  int armed_position_ = -1; ///< position enabled since the last result, -1 none
  bool result_hold_ = false;
  bool have_result_seq_ = false;
  std::uint32_t last_result_seq_ = 0;
  TimeNs modbus_error_at_ = kNever;
  TimeNs last_result_at_ = kNever; ///< last result of a rundown we enabled

  // Output.
  ToolCommand command_;
  DisableReason reason_ = DisableReason::NoCycle;
  TimeNs disabled_at_ = kNever;
  AlarmKind alarm_ = AlarmKind::None;
  std::uint32_t faults_ = 0;

  // Latest tracker output, summarised (no copy of the hypotheses).
  bool have_track_ = false;
  Vec3 tip_;
  Vec3 tool_axis_{0.0, 0.0, 1.0};
  bool fastening_ = false;
  bool in_holder_known_ = false;
  bool in_holder_ = false;
  bool single_hypothesis_ = true;
  BoltIndex hypotheses_bolt_ = kNoBolt; ///< the tip bolt all live hypotheses agree on
  bool hypotheses_agree_ = true;
  double confidence_ = 1.0; ///< weight share at the due bolt (else visit_)
  BoltIndex visit_ = kNoBolt;
  /// The bolt whose OK advanced the sequence, while the tip has not yet left it.
  BoltIndex settled_bolt_ = kNoBolt;
  TimeNs settled_outside_since_ = kNever;
  /// The bolt not due whose visit was Blocked, while the tip has not yet left it.
  BoltIndex blocked_bolt_ = kNoBolt;
  TimeNs blocked_outside_since_ = kNever;

  LinkTimes links_;
  TimeNs now_ = kNever;

  std::array<Event, kMaxEventsPerUpdate> events_{};
  std::size_t event_count_ = 0;
  std::size_t dropped_ = 0;
  Event overflow_{};
};

} // namespace fastrack::interlock
