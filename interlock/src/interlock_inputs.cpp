// The interlock's input handlers: tracker output, link health, the tool
// controller's feedback and the operator's commands.
#include <fastrack/interlock/interlock.hpp>

#include <algorithm>

namespace fastrack::interlock {

std::span<const Event> Interlock::update_track(const TrackState& track, TimeNs now,
                                               const LinkTimes& links) {
  begin(now);
  merge_links(links);
  have_track_ = true;
  tip_ = track.tip;
  tool_axis_ = track.tool_axis;

  if (track.valid) {
    clear(FaultKind::TrackerInvalid);
    clear(FaultKind::HeadingUnobserved);
  } else if (track.heading_unobserved) {
    clear(FaultKind::TrackerInvalid);
    raise(FaultKind::HeadingUnobserved);
  } else {
    clear(FaultKind::HeadingUnobserved);
    raise(FaultKind::TrackerInvalid);
  }
  // NaN sigma compares false: treat it as diverged too.
  if (track.valid && !(track.tip_sigma <= params_.max_tip_sigma_m)) {
    raise(FaultKind::TrackerDiverged);
  } else if (track.valid) {
    clear(FaultKind::TrackerDiverged);
  }

  // Summarise the hypotheses: do all live ones agree on the tip's bolt?
  single_hypothesis_ = track.hypotheses.empty();
  hypotheses_agree_ = true;
  hypotheses_bolt_ = kNoBolt;
  bool first = true;
  for (const auto& h : track.hypotheses) {
    if (!(h.weight > params_.live_hypothesis_weight)) {
      continue;
    }
    if (first) {
      hypotheses_bolt_ = h.tip_bolt;
      first = false;
    } else if (h.tip_bolt != hypotheses_bolt_) {
      hypotheses_agree_ = false;
    }
  }
  if (!single_hypothesis_ && first) {
    hypotheses_agree_ = false; // hypotheses but none alive: nothing to trust
  }

  if (track.valid) {
    update_departure(track.fastening);
    update_nok_hold(track.fastening);
    update_visit();
  } else {
    visit_ = kNoBolt; // an invalid sample says nothing about leaving the settled bolt
  }

  // Confidence of the bolt that matters: the due one in a cycle, else the visited one.
  const BoltIndex of = cycle_active_ ? due_bolt() : visit_;
  if (single_hypothesis_) {
    confidence_ = 1.0;
  } else {
    double at = 0.0;
    double total = 0.0;
    for (const auto& h : track.hypotheses) {
      total += h.weight;
      at += h.tip_bolt == of ? h.weight : 0.0;
    }
    confidence_ = total > 0.0 ? at / total : 0.0;
  }

  // IMU fastening while the tool is disabled and not running: bypass. Only
  // the rising edge counts, and not right after enable dropped (the detector
  // lags the end of an enabled rundown). Not when the controller itself reports,
  // freshly, that the tool is neither enabled nor running: the alarm is for a tool
  // that ran while it should not have, and its controller's word says it did not
  // (a RUNNING or a result it reports while disabled is RunningDisabled).
  // Timed by the sample's own time (the device's clock mapped to the host's), not by when
  // it was read: samples that waited in the serial line's buffer (a loaded host, a fast
  // replay) describe vibration from before they were read.
  const TimeNs sampled_at = track.t > 0 ? std::min(track.t, now_) : now_;
  const bool late_detection =
      last_result_at_ != kNever && sampled_at - last_result_at_ <= fastening_lag_ns_;
  // The controller reports its status on a change; while the link keeps exchanging, the
  // last status it reported still stands, so the status is as fresh as the link.
  const TimeNs status_holds_at = std::max(tool_status_at_, links_.tool);
  const bool controller_says_idle = tool_echo_known_ && !tool_enabled_echo_ && !tool_running_ &&
                                    tool_status_at_ != kNever &&
                                    now_ - status_holds_at <= tool_stale_ns_;
  if (track.fastening && !fastening_ && !command_.enable && !rundown_ && !in_disable_grace() &&
      !late_detection && !controller_says_idle) {
    raise_alarm(AlarmKind::Bypass);
  }
  fastening_ = track.fastening;
  if (!fastening_) {
    result_hold_ = false; // the motion of the last rundown is over
  }

  // Holder: taking the tool out starts a cycle, putting it back ends it. A seat in a cycle
  // that has seen no lift and no enable is not an end: the tool was there all along (a
  // cycle started by command with the tool seated), or it is a resumed cycle's re-anchor.
  if (in_holder_known_ && track.in_holder != in_holder_) {
    if (track.in_holder) {
      if (anchor_pending_ && cycle_active_) {
        anchor_pending_ = false;
        settled_bolt_ = kNoBolt;
        emit(EventKind::Anchored).source = CycleSource::Holder;
      } else if (left_holder_) {
        end_cycle(CycleSource::Holder);
      }
    } else if (cycle_active_) {
      left_holder_ = true;
    } else {
      start_cycle(CycleSource::Holder);
    }
  }
  in_holder_known_ = true;
  in_holder_ = track.in_holder;
  return finish();
}

bool Interlock::has_left(BoltIndex bolt, bool fastening, TimeNs dwell,
                         TimeNs& outside_since) const {
  const bool outside =
      !tip_inside(targets_[static_cast<std::size_t>(bolt)], tip_, params_.visit_exit_margin_m);
  if (!outside || fastening) {
    outside_since = kNever; // still there, or the motion at the bolt is not over
    return false;
  }
  if (outside_since == kNever) {
    outside_since = now_;
  }
  if (now_ - outside_since < dwell) {
    return false;
  }
  outside_since = kNever;
  return true;
}

void Interlock::update_departure(bool fastening) {
  // The bolt just fastened: a return to it after the tip has left is a new try.
  if (settled_bolt_ != kNoBolt &&
      has_left(settled_bolt_, fastening, departure_ns_, settled_outside_since_)) {
    settled_bolt_ = kNoBolt;
  }
  // The bolt a visit was blocked at: likewise.
  if (blocked_bolt_ != kNoBolt &&
      has_left(blocked_bolt_, fastening, departure_ns_, blocked_outside_since_)) {
    blocked_bolt_ = kNoBolt;
  }
}

void Interlock::update_nok_hold(bool fastening) {
  if (!nok_hold_ || !cycle_active_) {
    return;
  }
  // Left the bolt for nok_departure_ms of valid samples: the return is the retry.
  if (has_left(due_bolt(), fastening, nok_departure_ns_, nok_outside_since_)) {
    nok_hold_ = false;
  }
}

void Interlock::update_visit() {
  if (visit_ != kNoBolt &&
      tip_inside(targets_[static_cast<std::size_t>(visit_)], tip_, params_.visit_exit_margin_m)) {
    return; // still at the same bolt
  }
  visit_ = kNoBolt;
  double best = 0.0;
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    if (!tip_inside(targets_[i], tip_)) {
      continue;
    }
    const double d = (tip_ - targets_[i].position).norm();
    if (visit_ == kNoBolt || d < best) {
      visit_ = static_cast<BoltIndex>(i);
      best = d;
    }
  }
  // A new visit at a bolt that is not the due one: block it, once per visit (the tip
  // back inside the bolt it was blocked at, before it has left it, is the same visit). The
  // bolt just fastened, before the tip has left it, is the visit that fastened it.
  if (visit_ != kNoBolt && cycle_active_ && visit_ != due_bolt() && visit_ != settled_bolt_ &&
      visit_ != blocked_bolt_) {
    emit(EventKind::Blocked);
    blocked_bolt_ = visit_;
    blocked_outside_since_ = kNever;
  }
}

void Interlock::merge_links(const LinkTimes& links) {
  // Tool inputs also move links_.tool, so keep the newest of both.
  links_.imu = std::max(links_.imu, links.imu);
  links_.balancer = std::max(links_.balancer, links.balancer);
  links_.tool = std::max(links_.tool, links.tool);
  links_.tool_exchanges = std::max(links_.tool_exchanges, links.tool_exchanges);
  links_.balancer_lost = links.balancer_lost; // a state, not a time: the caller's latest word
}

std::span<const Event> Interlock::update_links(TimeNs now, const LinkTimes& links) {
  begin(now);
  merge_links(links);
  periodic_check_ = true;
  const auto events = finish();
  periodic_check_ = false;
  return events;
}

std::span<const Event> Interlock::update_tool_status(const ToolStatus& status) {
  begin(status.t);
  links_.tool = std::max(links_.tool, status.t);
  tool_ready_ = status.ready;

  if (status.fault) {
    raise(FaultKind::ToolFault);
  }
  tool_fault_bit_ = status.fault;

  if (status.pset_active >= 0 && pset_confirmed_ && status.pset_active != command_.pset) {
    raise(FaultKind::ConfigMismatch); // the Pset changed under us
  }

  if (status.running && !tool_running_) {
    if (command_.enable && cycle_active_) {
      rundown_ = true;
      running_fell_at_ = kNever;
      emit(EventKind::RundownStarted);
    } else if (!(armed_position_ >= 0 && in_disable_grace())) {
      // Not the late echo of a rundown we enabled a moment ago.
      raise_alarm(AlarmKind::RunningDisabled);
    }
  } else if (!status.running && tool_running_ && rundown_) {
    running_fell_at_ = status.t; // the result should follow soon
  }
  tool_running_ = status.running;
  tool_echo_known_ = status.echo_known;
  tool_enabled_echo_ = status.enabled_echo;
  tool_status_at_ = status.t;
  return finish();
}

std::span<const Event> Interlock::update_pset_readback(const PsetReadback& readback) {
  begin(readback.t);
  links_.tool = std::max(links_.tool, readback.t);
  const bool for_request = cycle_active_ && readback.sequence_index == command_.sequence_index &&
                           readback.pset == command_.pset &&
                           readback.torque_cnm == command_.torque_cnm;
  if (for_request && !pset_confirmed_) {
    if (readback.pset_active == command_.pset &&
        readback.torque_readback_cnm == command_.torque_cnm) {
      pset_confirmed_ = true;
      emit(EventKind::PsetConfirmed);
    } else {
      raise(FaultKind::ConfigMismatch);
    }
  }
  // A readback of an older request is stale: the driver will send the new one.
  return finish();
}

std::span<const Event> Interlock::update_tool_result(const ToolResult& result) {
  begin(result.t);
  links_.tool = std::max(links_.tool, result.t);
  if (have_result_seq_ && result.result_seq == last_result_seq_) {
    return finish(); // the same rundown reported twice
  }
  have_result_seq_ = true;
  last_result_seq_ = result.result_seq;

  // The tool controller runs only while enabled, so a result since the last
  // enable belongs to the position that was enabled.
  const int position = armed_position_;
  if (position >= 0) {
    last_result_at_ = now_;
  }
  end_rundown();
  armed_position_ = -1;

  // The run after a NOK with the rework Pset selected loosened the joint: not an attempt.
  const bool rework_run =
      rework_pending_ && cycle_active_ && position >= 0 && position == position_;
  Event& e = emit(rework_run ? EventKind::Reworked : EventKind::FasteningResult);
  ResultRecord& r = e.result;
  r.tool_ok = result.ok;
  r.pset = result.pset;
  r.final_torque_cnm = result.final_torque_cnm;
  r.final_angle_ddeg = result.final_angle_ddeg;
  r.torque_status = result.torque_status;
  r.angle_status = result.angle_status;
  r.result_seq = result.result_seq;

  if (!cycle_active_ || position < 0 || position != position_) {
    r.attributed = false;
    e.sequence_index = -1;
    if (position < 0) {
      raise_alarm(AlarmKind::RunningDisabled); // never enabled since the last result
    }
    return finish(); // else: the rundown of a cycle that was stopped meanwhile
  }
  const BoltTarget& target = targets_[static_cast<std::size_t>(due_bolt())];
  // Enable drops with every result (wire.md §3) and returns only with a
  // tracker sample after it that shows no fastening motion.
  result_hold_ = true;
  e.bolt_at = due_bolt(); // the rundown started inside its tolerance
  if (rework_run) {
    const int rework = params_.config.rework_pset;
    r.attributed = true;
    r.requested_pset = rework;
    r.torque_target_cnm = target.torque_cnm;
    r.attempt = nok_count_; // the NOK it loosened
    r.ok = result.ok && result.pset == rework;
    if (result.pset != rework) {
      raise(FaultKind::ConfigMismatch);
    } else if (r.ok) {
      rework_pending_ = false; // loosened: the bolt's own Pset for the retry
      request_pset();
    }
    return finish();
  }
  const bool pset_ok = result.pset == target.pset;
  r.attributed = true;
  r.requested_pset = target.pset;
  r.torque_target_cnm = target.torque_cnm;
  r.attempt = nok_count_ + 1;
  r.ok = result.ok && pset_ok;
  if (!pset_ok) {
    raise(FaultKind::ConfigMismatch);
  }
  if (r.ok) {
    done_[static_cast<std::size_t>(position_)] = 1;
    settled_bolt_ = due_bolt();
    settled_outside_since_ = kNever;
    advance();
  } else {
    ++nok_count_;
    if (params_.config.rework_pset > 0) {
      // The joint is loosened at the bolt first: the rework Pset, then enable there.
      rework_pending_ = true;
      request_pset();
    } else {
      // The operator takes the tool off the bolt before the retry: it stays disabled (and
      // the visit there is the same visit) until the tip has left the bolt.
      nok_hold_ = true;
      nok_outside_since_ = kNever;
    }
    if (nok_count_ > params_.config.nok_retries) {
      raise_alarm(AlarmKind::NokLimit);
    }
  }
  return finish();
}

std::span<const Event> Interlock::update_tool_error(TimeNs t, int /*code*/,
                                                    std::uint64_t good_exchanges) {
  begin(t);
  modbus_error_at_ = now_;
  // The good exchanges that clear it are counted from here (another error restarts it).
  modbus_error_exchanges_ = good_exchanges != 0 ? good_exchanges : links_.tool_exchanges;
  raise(FaultKind::ToolLinkError);
  return finish();
}

std::span<const Event> Interlock::update_command(OperatorCommand command, TimeNs t) {
  begin(t);
  switch (command) {
  case OperatorCommand::CycleStart:
    start_cycle(CycleSource::Command);
    break;
  case OperatorCommand::CycleStop:
    end_cycle(CycleSource::Command);
    break;
  case OperatorCommand::AlarmAcknowledge:
    // The NOK limit is a quality decision: the operator's acknowledgement is not enough.
    if (alarm_ != AlarmKind::None && alarm_ != AlarmKind::NokLimit) {
      emit(EventKind::AlarmAcknowledged).alarm = alarm_;
      alarm_ = AlarmKind::None;
    }
    break;
  case OperatorCommand::SupervisorAcknowledge:
    if (alarm_ != AlarmKind::None) {
      emit(EventKind::AlarmAcknowledged).alarm = alarm_;
      if (alarm_ == AlarmKind::NokLimit) {
        nok_count_ = 0; // the same bolt gets its retries again
      }
      alarm_ = AlarmKind::None;
    }
    break;
  case OperatorCommand::FaultReset:
    if (has(FaultKind::ToolLinkError) && links_.tool != kNever && links_.tool > modbus_error_at_) {
      clear(FaultKind::ToolLinkError);
    }
    if (has(FaultKind::ToolFault) && !tool_fault_bit_) {
      clear(FaultKind::ToolFault);
    }
    clear(FaultKind::ConfigMismatch);
    clear(FaultKind::ResultMissing);
    break;
  case OperatorCommand::SkipBolt:
    if (cycle_active_ && position_ >= 0 && !rundown_) {
      emit(EventKind::BoltSkipped);
      done_[static_cast<std::size_t>(position_)] = kSkipped;
      settled_bolt_ = kNoBolt;
      advance();
    }
    break;
  }
  return finish();
}

} // namespace fastrack::interlock
