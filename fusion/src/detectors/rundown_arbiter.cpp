// One identification per rundown (rundown_arbiter.hpp).
#include <fastrack/fusion/detectors/rundown_arbiter.hpp>

namespace fastrack::fusion {

void RundownArbiter::reset() {
  *this = RundownArbiter(params_);
}

void RundownArbiter::start(RundownSource source, BoltIndex bolt) {
  claim_open_ = true;
  unclaimed_imu_end_ = false;
  have_claim_point_ = false;
  onset_ = true;
  onset_source_ = source;
  onset_bolt_ = bolt;
}

void RundownArbiter::update_tool(const ToolRunEvent& e) {
  switch (e.kind) {
  case ToolRunKind::LinkUp:
    linked_ = true;
    break;
  case ToolRunKind::LinkDown:
    // A new link may be another controller: whether it reports RUNNING is learnt again.
    linked_ = false;
    reports_running_ = false;
    tool_running_ = false;
    known_disabled_ = false;
    seen_enabled_ = false;
    break;
  case ToolRunKind::Enabled:
    linked_ = true;
    enabled_ = e.bolt;
    known_disabled_ = false;
    seen_enabled_ = true;
    break;
  case ToolRunKind::Disabled:
    linked_ = true;
    // Only once this link has enabled the tool: before that (a restart waiting for its
    // re-anchor) a vibration at a bolt is how the station finds where the tool is.
    known_disabled_ = seen_enabled_;
    break;
  case ToolRunKind::Running:
    linked_ = true;
    reports_running_ = true;
    // An IMU claim is this rundown only if its vibration is on now (RUNNING is polled:
    // it comes a little after the motor starts); an older claim was something else.
    if (claim_open_ && !imu_.active()) {
      claim_open_ = false;
    }
    if (!tool_running_ && !claim_open_) {
      pending_ = true;
      pending_bolt_ = e.bolt != kNoBolt ? e.bolt : enabled_;
    }
    tool_running_ = true;
    claim_open_ = true; // an IMU claim open now is this rundown
    break;
  case ToolRunKind::Result: {
    linked_ = true;
    const bool late_for_imu =
        unclaimed_imu_end_ && seconds(e.t - imu_end_t_) <= params_.result_attribution_s;
    if (!claim_open_ && !pending_ && !late_for_imu) {
      pending_ = true; // a rundown nothing saw start: identify it now, on the bolt still
      pending_bolt_ = e.bolt != kNoBolt ? e.bolt : enabled_;
    }
    tool_running_ = false;
    claim_open_ = false;
    unclaimed_imu_end_ = false;
    have_result_ = true;
    result_t_ = e.t;
    break;
  }
  }
}

void RundownArbiter::update_imu(TimeNs t, const Eigen::Vector3d& force,
                                const Eigen::Vector3d& rate) {
  onset_ = false;
  imu_.update(t, force, rate);
  if (pending_) {
    pending_ = false;
    start(RundownSource::Tool, pending_bolt_);
    if (!tool_running_) {
      claim_open_ = false; // identified at its Result: closed already
    }
    return;
  }
  // With a controller that reports no RUNNING (Open Protocol has only its result), the IMU
  // starts a claim, but not for a vibration while the controller holds the tool disabled,
  // and not for the late onset of a rundown its Result already identified.
  // Late: the detector confirms an onset at most its own latency after the motor starts,
  // so a rundown shorter than that is seen after its Result, within that latency.
  const double detector_latency_s =
      params_.imu.evidence_window_s + params_.imu.onset_active_s + params_.imu.confirm_s;
  const bool echo_of_result =
      linked_ && have_result_ && seconds(t - result_t_) <= detector_latency_s;
  if (imu_.onset() && !reports_running_ && !(linked_ && known_disabled_) && !echo_of_result) {
    Eigen::Vector3d here;
    const bool located = imu_.start_point(here);
    // A claim whose Result never came (a vibration the controller did not run) does
    // not swallow a rundown somewhere else: the tool has moved to another bolt.
    const bool elsewhere = claim_open_ && !tool_running_ && located && have_claim_point_ &&
                           (here - claim_point_).norm() > params_.imu.leave_travel_m;
    if (!claim_open_ || elsewhere) {
      start(RundownSource::Imu, enabled_);
      claim_point_ = here;
      have_claim_point_ = located;
    }
  }
  if (imu_.ended() && !reports_running_ && claim_open_ && !tool_running_) {
    if (!linked_) {
      claim_open_ = false; // no controller to close it: the IMU's end does
    } else {
      // Linked: its Result closes the claim; an IMU end with none yet leaves it open
      // until then, and a later onset is the same rundown (see the header).
      unclaimed_imu_end_ = true;
      imu_end_t_ = t;
    }
  }
}

} // namespace fastrack::fusion
