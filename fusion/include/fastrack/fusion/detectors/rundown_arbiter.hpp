// Which rundowns a tracker identifies a bolt for: exactly one per rundown.
//
// The tool controller knows when a rundown starts and ends; where it reports it,
// that decides (ToolRunEvent). Otherwise the IMU's RundownDetector does:
//  - the controller reports RUNNING (seen once since its link came up): every
//    Running starts a rundown, its Result ends it; IMU onsets are ignored;
//  - the controller is linked but has not reported RUNNING (it may never): the
//    IMU's onset starts a rundown and claims it; the controller's next Result ends
//    the claim. Further IMU onsets before that Result are the same rundown (a pause
//    longer than the detector bridges). A Running that comes while a claim is open
//    is that rundown too (and from then on the controller decides). A Result with
//    no claim open is a rundown the IMU missed: identified at the Result, with the
//    tool still on the bolt — unless an unclaimed IMU rundown ended within
//    `result_attribution_s` before it (its result, arriving late);
//  - no controller (offline, no tool.log): the IMU detector alone.
// The bolt the interlock enabled (Enabled / Running) is offered as the prior of
// the bolt update. Pure: no clock, no allocation.
#pragma once

#include <fastrack/core/tool_run_event.hpp>
#include <fastrack/fusion/detectors/rundown_detector.hpp>

namespace fastrack::fusion {

enum class RundownSource {
  None,
  Imu,  ///< the IMU detector's onset
  Tool, ///< the controller's Running (or its Result, for a rundown the IMU missed)
};

struct RundownArbiterParams {
  RundownDetectorParams imu;
  /// A Result within this long after an IMU rundown ended is that rundown's, s.
  double result_attribution_s = 2.0;
};

class RundownArbiter {
public:
  explicit RundownArbiter(const RundownArbiterParams& params = {})
      : params_(params)
      , imu_(params.imu) {}

  void reset();
  void update_position(TimeNs t, const Eigen::Vector3d& p) { imu_.update_position(t, p); }
  void update_tool(const ToolRunEvent& event);
  /// One IMU sample (specific force, rate; tool frame); decides onset() / active() for it.
  void update_imu(TimeNs t, const Eigen::Vector3d& force, const Eigen::Vector3d& rate);

  /// Identify the fastened bolt on this sample.
  bool onset() const { return onset_; }
  /// A rundown is on (the tool is held on a bolt).
  bool active() const { return tool_running_ || imu_.active(); }
  RundownSource onset_source() const { return onset_source_; }
  /// The bolt the controller was enabled for at the latest onset (kNoBolt: unknown).
  BoltIndex enabled_bolt() const { return onset_bolt_; }
  /// The controller's reports decide (it has reported RUNNING on this link).
  bool controller_decides() const { return reports_running_; }
  const RundownDetector& imu() const { return imu_; }

private:
  void start(RundownSource source, BoltIndex bolt);

  RundownArbiterParams params_;
  RundownDetector imu_;
  bool linked_ = false;
  bool reports_running_ = false;
  bool tool_running_ = false;
  bool claim_open_ = false; ///< a rundown identified and its Result not yet in
  bool unclaimed_imu_end_ = false;
  Eigen::Vector3d claim_point_{0, 0, 0}; ///< where the open claim's IMU rundown started
  bool have_claim_point_ = false;
  TimeNs imu_end_t_ = 0; ///< an IMU rundown with no Result ended then
  /// The controller said it holds the tool disabled (Disabled, no Enabled since): a
  /// vibration then is not a rundown it ran.
  bool known_disabled_ = false;
  bool seen_enabled_ = false; ///< this link has enabled the tool once
  bool have_result_ = false;
  TimeNs result_t_ = 0;  ///< the last Result: an IMU onset soon after is its late echo
  bool pending_ = false; ///< a tool event started a rundown: identify on the next sample
  BoltIndex pending_bolt_ = kNoBolt;
  BoltIndex enabled_ = kNoBolt;
  bool onset_ = false;
  RundownSource onset_source_ = RundownSource::None;
  BoltIndex onset_bolt_ = kNoBolt;
};

} // namespace fastrack::fusion
