// Construction, the enabling decision and the cycle bookkeeping. The input
// handlers are in interlock_inputs.cpp.
#include <fastrack/interlock/interlock.hpp>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace fastrack::interlock {

namespace {

TimeNs ms_to_ns(double ms) {
  return static_cast<TimeNs>(ms * 1e6);
}

} // namespace

Interlock::Interlock(const config::Station& station)
    : Interlock(station, [&] {
      InterlockParams p;
      p.config = station.interlock;
      return p;
    }()) {}

Interlock::Interlock(const config::Station& station, const InterlockParams& params)
    : params_(params)
    , imu_stale_ns_(ms_to_ns(params.config.imu_stale_ms))
    , balancer_stale_ns_(ms_to_ns(params.config.balancer_stale_ms))
    , tool_stale_ns_(ms_to_ns(params.config.tool_stale_ms))
    , grace_ns_(ms_to_ns(params.disable_grace_ms))
    , result_timeout_ns_(ms_to_ns(params.result_timeout_ms))
    , departure_ns_(ms_to_ns(params.departure_ms))
    , fastening_lag_ns_(ms_to_ns(params.fastening_lag_ms))
    , stale_confirm_ns_(ms_to_ns(params.stale_confirm_ms))
    , exit_dwell_ns_(ms_to_ns(params.config.enable_exit_dwell_ms))
    , nok_departure_ns_(ms_to_ns(params.nok_departure_ms)) {
  targets_.reserve(station.bolts.size());
  for (const auto& b : station.bolts) {
    targets_.push_back(make_target(b));
  }
  // The hysteresis must not let the widened shape reach any other bolt's: its margin is
  // at most half the gap between the two shapes (each taken as its bounding sphere).
  const double extra = std::max(0.0, params.config.enable_exit_factor - 1.0);
  exit_margin_m_.assign(targets_.size(), 0.0);
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    double margin = extra * targets_[i].radius;
    for (std::size_t j = 0; j < targets_.size(); ++j) {
      if (j == i) {
        continue;
      }
      const double gap = (targets_[i].position - targets_[j].position).norm() -
                         bounding_radius(targets_[i]) - bounding_radius(targets_[j]);
      margin = std::min(margin, std::max(0.0, gap / 2.0));
    }
    exit_margin_m_[i] = margin;
  }
  sequence_.reserve(station.sequence.size());
  for (const auto& id : station.sequence) {
    BoltIndex found = kNoBolt;
    for (std::size_t i = 0; i < station.bolts.size(); ++i) {
      if (station.bolts[i].id == id) {
        found = static_cast<BoltIndex>(i);
        break;
      }
    }
    if (found == kNoBolt) {
      throw std::invalid_argument("interlock: sequence names bolt \"" + id +
                                  "\", which the station does not define");
    }
    sequence_.push_back(found);
  }
  done_.assign(sequence_.size(), 0);
}

InterlockStatus Interlock::status() const {
  InterlockStatus s;
  s.cycle_active = cycle_active_;
  s.sequence_index = position_;
  s.due_bolt = due_bolt();
  for (auto d : done_) {
    s.bolts_done += d != 0 ? 1 : 0;
  }
  s.sequence_length = static_cast<int>(sequence_.size());
  s.enabled = command_.enable;
  s.reason = reason_;
  s.rundown = rundown_;
  s.pset_confirmed = pset_confirmed_;
  s.nok_count = nok_count_;
  s.retries_left = cycle_active_ ? std::max(0, params_.config.nok_retries - nok_count_) : 0;
  s.faults = faults_;
  s.alarm = alarm_;
  s.bolt_at = visit_;
  return s;
}

BoltIndex Interlock::due_bolt() const {
  return cycle_active_ && position_ >= 0 ? sequence_[static_cast<std::size_t>(position_)] : kNoBolt;
}

// --- the event buffer -------------------------------------------------------

void Interlock::begin(TimeNs t) {
  event_count_ = 0;
  if (t > now_) {
    now_ = t; // inputs from several sources may interleave slightly out of order
  }
}

std::span<const Event> Interlock::finish() {
  evaluate();
  return {events_.data(), event_count_};
}

Event& Interlock::emit(EventKind kind) {
  Event& e = event_count_ < events_.size() ? events_[event_count_++] : overflow_;
  if (&e == &overflow_) {
    ++dropped_;
  }
  e = Event{};
  e.kind = kind;
  e.t = now_;
  e.bolt_at = visit_;
  e.bolt_due = due_bolt();
  e.sequence_index = cycle_active_ ? position_ : -1;
  e.tip = tip_;
  e.confidence = confidence_;
  return e;
}

// --- the decision -----------------------------------------------------------

bool Interlock::unambiguous_at(BoltIndex bolt) const {
  return single_hypothesis_ || (hypotheses_agree_ && hypotheses_bolt_ == bolt);
}

DisableReason Interlock::placement(double margin) const {
  const BoltIndex due = due_bolt();
  const BoltTarget& target = targets_[static_cast<std::size_t>(due)];
  if (!have_track_ || !tip_inside(target, tip_, margin)) {
    return DisableReason::NotAtDueBolt;
  }
  if (!axis_within(target, tool_axis_)) {
    return DisableReason::AngleOutOfTolerance;
  }
  if (!unambiguous_at(due)) {
    return DisableReason::Ambiguous;
  }
  return DisableReason::None;
}

DisableReason Interlock::first_failing() {
  if (!cycle_active_) {
    return DisableReason::NoCycle;
  }
  if (alarm_ != AlarmKind::None) {
    return DisableReason::Alarm;
  }
  if (rundown_) {
    return DisableReason::None; // not cut: faults that must cut it ended it when raised
  }
  if (faults_ != 0) {
    return DisableReason::Fault;
  }
  if (anchor_pending_) {
    return DisableReason::AnchorPending;
  }
  if (!tool_ready_) {
    return DisableReason::ToolNotReady;
  }
  if (!pset_confirmed_) {
    return DisableReason::PsetPending;
  }
  if (result_hold_) {
    return DisableReason::ResultHold;
  }
  if (nok_hold_) {
    return DisableReason::LeaveAfterNok;
  }
  // Enable proper needs the shape, the cone and no live hypothesis elsewhere.
  const DisableReason strict = placement(0.0);
  const bool holding = command_.enable && armed_position_ == position_;
  if (strict == DisableReason::None || !holding) {
    outside_since_ = kNever;
    return strict;
  }
  // Hysteresis, once enabled here: leave at once beyond the widened shape, else only after
  // the dwell outside the shape proper (a tip on the edge does not flip enable per sample).
  const double margin = exit_margin_m_[static_cast<std::size_t>(due_bolt())];
  if (!tip_inside(targets_[static_cast<std::size_t>(due_bolt())], tip_, margin)) {
    outside_since_ = kNever;
    return DisableReason::NotAtDueBolt;
  }
  if (outside_since_ == kNever) {
    outside_since_ = now_;
  }
  return now_ - outside_since_ < exit_dwell_ns_ ? DisableReason::None : strict;
}

void Interlock::apply(DisableReason reason) {
  const bool enable = reason == DisableReason::None;
  reason_ = reason;
  if (enable == command_.enable) {
    return;
  }
  command_.enable = enable;
  if (enable) {
    armed_position_ = position_;
    left_holder_ = true; // the tool is out and working: seating it now ends the cycle
    emit(EventKind::Enabled);
  } else {
    disabled_at_ = now_;
    emit(EventKind::Disabled).reason = reason;
  }
}

void Interlock::evaluate() {
  refresh_link_faults();
  if (rundown_ && running_fell_at_ != kNever && now_ - running_fell_at_ > result_timeout_ns_) {
    end_rundown();
    raise(FaultKind::ResultMissing);
  }
  apply(first_failing());
}

void Interlock::check_link(FaultKind f, TimeNs last, TimeNs limit, TimeNs& late_at) {
  if (last != kNever && now_ - last <= limit) {
    late_at = kNever;
    clear(f);
    return;
  }
  if (has(f)) {
    return;
  }
  if (last == kNever) {
    raise(f); // never heard of: nothing to debounce
    return;
  }
  // Lateness is judged only by the periodic check, in processing time. Any other input may
  // be one of a backlog read after the loop was held up: it carries its own (old) arrival
  // time while now_ has moved on with a fresher input, so it would find a link late whose
  // samples are waiting to be read a moment later.
  if (!periodic_check_) {
    return;
  }
  // First late check: a warning. The loop may have been held up with the samples already
  // waiting to be read; the next periodic check, at least stale_confirm_ms later, comes after
  // that backlog, so if it still finds the link late (no fresh sample between), it is a fault.
  if (late_at == kNever) {
    late_at = now_;
    emit(EventKind::LateWarning).fault = f;
  } else if (now_ - late_at >= stale_confirm_ns_) {
    raise(f);
  }
}

void Interlock::refresh_link_faults() {
  check_link(FaultKind::ImuStale, links_.imu, imu_stale_ns_, imu_late_at_);
  if (links_.balancer_lost) {
    // Newest-time merging would keep the last position's time: a lost node faults at once.
    balancer_late_at_ = kNever;
    raise(FaultKind::BalancerStale);
  } else {
    check_link(FaultKind::BalancerStale, links_.balancer, balancer_stale_ns_, balancer_late_at_);
  }
  check_link(FaultKind::ToolLinkStale, links_.tool, tool_stale_ns_, tool_late_at_);
  if (has(FaultKind::ToolLinkError) &&
      links_.tool_exchanges >=
          modbus_error_exchanges_ +
              static_cast<std::uint64_t>(std::max(1, params_.config.modbus_clear_exchanges))) {
    clear(FaultKind::ToolLinkError); // a run of good exchanges: the link is healthy again
  }
}

void Interlock::raise(FaultKind f) {
  if (has(f)) {
    return;
  }
  faults_ |= bit(f);
  emit(EventKind::Fault).fault = f;
  switch (f) {
  case FaultKind::ToolLinkError:
  case FaultKind::ConfigMismatch:
    // The tool controller's registers can no longer be trusted to hold the
    // due bolt's Pset: ask again and wait for a fresh readback.
    if (cycle_active_) {
      request_pset();
    }
    [[fallthrough]];
  case FaultKind::ToolLinkStale:
  case FaultKind::ToolFault:
    end_rundown();
    break;
  default:
    break; // sensor and tracker faults do not cut a rundown (see interlock.hpp)
  }
}

void Interlock::clear(FaultKind f) {
  if (!has(f)) {
    return;
  }
  faults_ &= ~bit(f);
  emit(EventKind::FaultCleared).fault = f;
}

void Interlock::raise_alarm(AlarmKind a) {
  alarm_ = a; // a newer alarm replaces the shown kind; one acknowledgement clears the latch
  emit(EventKind::Alarm).alarm = a;
}

bool Interlock::in_disable_grace() const {
  return disabled_at_ != kNever && now_ - disabled_at_ <= grace_ns_;
}

// --- cycle --------------------------------------------------------------------

void Interlock::start_cycle(CycleSource source) {
  if (cycle_active_ || sequence_.empty()) {
    return;
  }
  cycle_active_ = true;
  std::fill(done_.begin(), done_.end(), std::uint8_t{0});
  nok_count_ = 0;
  position_ = 0;
  armed_position_ = -1;
  result_hold_ = false;
  nok_hold_ = false;
  rework_pending_ = false;
  settled_bolt_ = kNoBolt;
  blocked_bolt_ = kNoBolt;
  left_holder_ = source == CycleSource::Holder;
  anchor_pending_ = false;
  last_done_bolt_ = kNoBolt;
  emit(EventKind::CycleStarted).source = source;
  request_pset();
}

void Interlock::end_cycle(CycleSource source) {
  if (!cycle_active_) {
    return;
  }
  bool complete = true;
  for (auto d : done_) {
    complete = complete && d != 0;
  }
  emit(complete ? EventKind::CycleCompleted : EventKind::CycleAborted).source = source;
  cycle_active_ = false;
  position_ = -1;
  nok_count_ = 0;
  rundown_ = false;
  running_fell_at_ = kNever;
  // armed_position_ stays: a result still due from a rundown of this cycle is
  // then recorded (unattributed) without a RunningDisabled alarm.
  result_hold_ = false;
  nok_hold_ = false;
  rework_pending_ = false;
  anchor_pending_ = false;
  pset_confirmed_ = false;
  settled_bolt_ = kNoBolt;
  blocked_bolt_ = kNoBolt;
  // Keep enable as it is: evaluate() drops it and reports Disabled(NoCycle).
  const bool enabled = command_.enable;
  command_ = ToolCommand{};
  command_.enable = enabled;
}

void Interlock::advance() {
  position_ = -1;
  for (std::size_t i = 0; i < done_.size(); ++i) {
    if (done_[i] == 0) {
      position_ = static_cast<int>(i);
      break;
    }
  }
  nok_count_ = 0;
  nok_hold_ = false;
  rework_pending_ = false;
  if (position_ < 0) {
    end_cycle(CycleSource::Sequence);
    return;
  }
  request_pset();
}

void Interlock::request_pset() {
  const BoltIndex bolt = due_bolt();
  const BoltTarget& target = targets_[static_cast<std::size_t>(bolt)];
  command_.bolt = bolt;
  command_.sequence_index = position_;
  // The rework run keeps the bolt's torque target: the loosen program has its own.
  command_.pset = rework_pending_ ? params_.config.rework_pset : target.pset;
  command_.torque_cnm = target.torque_cnm;
  pset_confirmed_ = false;
  emit(EventKind::PsetRequested);
}

void Interlock::end_rundown() {
  rundown_ = false;
  running_fell_at_ = kNever;
}

std::span<const Event> Interlock::resume_cycle(TimeNs t, std::span<const int> ok_positions,
                                               std::span<const int> skipped_positions,
                                               int due_nok_count) {
  begin(t);
  end_cycle(CycleSource::Resume);
  if (!sequence_.empty()) {
    cycle_active_ = true;
    std::fill(done_.begin(), done_.end(), std::uint8_t{0});
    const auto mark = [this](std::span<const int> positions, std::uint8_t state) {
      for (int p : positions) {
        if (p >= 0 && static_cast<std::size_t>(p) < done_.size()) {
          done_[static_cast<std::size_t>(p)] = state;
        }
      }
    };
    mark(skipped_positions, kSkipped);
    mark(ok_positions, kOk); // a bolt both skipped and OK was fastened after all
    armed_position_ = -1;
    result_hold_ = false;
    nok_hold_ = false;
    rework_pending_ = false;
    settled_bolt_ = kNoBolt;
    blocked_bolt_ = kNoBolt;
    left_holder_ = false;
    last_done_bolt_ = kNoBolt;
    for (std::size_t i = 0; i < done_.size(); ++i) {
      if (done_[i] == kOk) {
        last_done_bolt_ = sequence_[i]; // the journal keeps the sequence order; the tool
                                        // was not necessarily at a skipped one
      }
    }
    position_ = 0; // for the CycleStarted event; advance() finds the first not OK
    Event& e = emit(EventKind::CycleStarted);
    e.source = CycleSource::Resume;
    advance();
    e.sequence_index = position_;
    e.bolt_due = due_bolt();
    if (cycle_active_) {
      // The restarted tracker does not know the pose: no enable until it is re-anchored.
      anchor_pending_ = true;
      Event& ask = emit(EventKind::AnchorNeeded);
      ask.bolt_at = last_done_bolt_;
      nok_count_ = std::max(0, due_nok_count);
      if (nok_count_ > params_.config.nok_retries) {
        raise_alarm(AlarmKind::NokLimit);
      }
    }
  }
  return finish();
}

std::span<const Event> Interlock::anchor_at_bolt(TimeNs t, BoltIndex bolt) {
  begin(t);
  if (anchor_pending_ && cycle_active_ && bolt != kNoBolt) {
    // A bolt identification re-anchors the tracker's pose at that bolt (thesis §6.3), at
    // whichever bolt the operator went to; the one asked for is the last one done.
    anchor_pending_ = false;
    bool done_bolt = false;
    for (std::size_t i = 0; i < done_.size(); ++i) {
      done_bolt = done_bolt || (done_[i] != 0 && sequence_[i] == bolt);
    }
    if (done_bolt) {
      settled_bolt_ = bolt; // the operator is at a bolt already done: not a Blocked try
      settled_outside_since_ = kNever;
    }
    Event& e = emit(EventKind::Anchored);
    e.bolt_at = bolt;
    e.source = CycleSource::None;
  }
  return finish();
}

std::span<const Event> Interlock::update_config_error(TimeNs t) {
  begin(t);
  raise(FaultKind::ConfigMismatch);
  return finish();
}

} // namespace fastrack::interlock
