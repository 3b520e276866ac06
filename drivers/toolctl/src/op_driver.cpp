#include "op_driver.hpp"

#include <fastrack/core/host_clock.hpp>
#include <fastrack/toolctl/register_map.hpp>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <sys/eventfd.h>
#include <unistd.h>

namespace fastrack::toolctl::detail {

namespace {

TimeNs from_ms(double ms) {
  return static_cast<TimeNs>(ms * 1e6);
}
TimeNs now() {
  return ToolController::now();
}
std::string ms_text(TimeNs t) {
  return std::to_string(t / 1000000) + " ms";
}
/// Highest MID 0001 revision asked first: rev 6 is the one that reports sequence numbers.
constexpr int kCommRevisionFirst = 6;
/// Results fetched with 0064 after a reconnect, at most (older ones are reported missing).
constexpr std::int64_t kCatchUpWindow = 20;
/// Poll period of the session loop when nothing happens (mailbox wakes it at once).
constexpr TimeNs kIdleTick = 50'000'000;
/// An answer this late is a doubt: the driver stops vouching for the link (architecture's
/// tool_stale_ms then disables the tool); loopback and LAN answers take a few ms.
constexpr TimeNs kDoubtAfter = 250'000'000;

} // namespace

std::unique_ptr<ToolBackend> make_open_protocol_backend(ToolController& owner) {
  return std::make_unique<OpDriver>(owner);
}

OpDriver::OpDriver(ToolController& owner)
    : owner_(owner)
    , params_(owner.params())
    , link_(owner.endpoint(), owner.params().open_protocol.station_id,
            owner.params().open_protocol.spindle_id, owner.params().send_timeout_ms)
    , answer_timeout_(from_ms(owner.params().answer_timeout_ms))
    , keep_alive_(static_cast<TimeNs>(owner.params().open_protocol.keep_alive_s * 1e9))
    , readback_timeout_(from_ms(owner.params().pset_readback_timeout_ms))
    , doubt_after_(kDoubtAfter) {
  const auto& op = params_.open_protocol;
  if (op.result_revision < 1 || op.result_revision > 2) {
    throw std::invalid_argument("Open Protocol result revision " +
                                std::to_string(op.result_revision) + " is not 1 or 2");
  }
  if (!(op.keep_alive_s > 0.0 && op.keep_alive_s < 15.0) || !(params_.answer_timeout_ms > 0.0) ||
      params_.max_resends < 0 || !(params_.send_timeout_ms > 0.0)) {
    throw std::invalid_argument("Open Protocol: keep_alive_s must be in (0, 15), "
                                "answer_timeout_ms and send_timeout_ms > 0, max_resends ≥ 0");
  }
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (wake_fd_ == -1) {
    throw std::runtime_error("toolctl: eventfd failed");
  }
}

OpDriver::~OpDriver() {
  ::close(wake_fd_);
}

void OpDriver::wake() {
  const std::uint64_t one = 1;
  [[maybe_unused]] const auto n = ::write(wake_fd_, &one, sizeof one);
}

bool OpDriver::stopping() {
  std::lock_guard lock(owner_.mutex_);
  return owner_.stopping_;
}

std::string OpDriver::describe(const OpMessage& m) {
  std::string text = "MID " + op_digits(m.header.mid, 4);
  if (m.header.revision != 1) {
    text += " rev " + std::to_string(m.header.revision);
  }
  if (m.header.mid == mid::kSelectPset || m.header.mid == mid::kVehicleId ||
      m.header.mid == mid::kOldResultRequest) {
    text += " (" + m.data + ")";
  }
  return text;
}

void OpDriver::run() {
  const TimeNs backoff_min = from_ms(params_.reconnect_min_ms);
  const TimeNs backoff_max = from_ms(params_.reconnect_max_ms);
  TimeNs backoff = backoff_min;
  int attempts = 0;
  bool had_link = false;
  while (!stopping()) {
    ++attempts;
    try {
      link_.connect();
      start_session(had_link);
      had_link = true;
      owner_.last_good_.store(now());
      owner_.link_up_.store(true);
      owner_.emit(ToolLinkUp{now(), link_.endpoint().text, attempts});
      publish_status(true);
      attempts = 0;
      backoff = backoff_min;
      serve();
      end_safely();
      break;
    } catch (const LinkError& e) {
      lost(e);
      if (owner_.wait_until(now() + backoff, std::nullopt)) {
        break;
      }
      backoff = std::min(backoff * 2, backoff_max);
    }
  }
  link_.close();
  owner_.link_up_.store(false);
}

void OpDriver::lost(const LinkError& e) {
  const TimeNs last_good = owner_.last_good_.load();
  link_.close();
  const bool was_up = owner_.link_up_.exchange(false);
  // The tool counts as disabled from now on (the interlock sees the fault); on the next link
  // 0042 goes first, before anything else.
  disabled_confirmed_ = false;
  prepared_ = false;
  read_back_ok_ = false;
  sent_part_.clear();
  status_known_ = false;
  outstanding_since_.reset();
  pset_active_ = -1;
  reported_on_link_.reset();
  ToolFault f;
  f.t = now();
  f.last_good = last_good;
  f.link_lost = true;
  f.error_number = e.error_number();
  f.what = std::string(was_up ? "link lost: " : "no link: ") + e.what();
  owner_.emit(f);
}

void OpDriver::start_session(bool reconnect) {
  // 0001 / 0002, stepping the revision down while the controller answers 0004 97.
  int revision = kCommRevisionFirst;
  OpCommStartAck ack;
  for (;;) {
    const auto reply = request(op::comm_start(revision));
    if (reply->header.mid == mid::kCommStartAck) {
      try {
        ack = parse_comm_start_ack(*reply);
      } catch (const OpFormatError& e) {
        throw LinkError(std::string("malformed MID 0002: ") + e.what(), EPROTO);
      }
      break;
    }
    const OpCommandError error = parse_command_error(*reply);
    if (error.code == op_error::kRevisionUnsupported && revision > 1) {
      --revision;
      continue;
    }
    throw LinkError("the controller refused MID 0001 rev " + std::to_string(revision) + ": error " +
                        std::to_string(error.code) + " (" + op_error_text(error.code) + ")",
                    ECONNREFUSED);
  }
  comm_revision_ = revision;
  const config::LinkAcks acks = params_.open_protocol.link_acks;
  link_.set_link_level(acks == config::LinkAcks::On ||
                       (acks == config::LinkAcks::Auto && ack.sequence_numbers.value_or(false)));
  std::fprintf(stderr,
               "toolctl: %s: communication started (MID 0002 rev %d, controller \"%s\", %s)\n",
               link_.endpoint().text.c_str(), revision, ack.controller_name.c_str(),
               link_.link_level() ? "link-level acks 9997/9998" : "application acks");

  // Fail safe first: whatever the controller remembers, the tool is off until we decide.
  disable(0);
  if (!disabled_confirmed_) {
    throw LinkError("the controller refused MID 0042 (disable tool) on a new link", EPROTO);
  }

  result_revision_ = params_.open_protocol.result_revision;
  for (;;) {
    const auto reply = request(op::result_subscribe(result_revision_));
    if (reply->header.mid == mid::kCommandAccepted) {
      break;
    }
    const OpCommandError error = parse_command_error(*reply);
    if (error.code == op_error::kResultSubscriptionExists) {
      break;
    }
    if (error.code == op_error::kRevisionUnsupported && result_revision_ > 1) {
      --result_revision_;
      continue;
    }
    throw LinkError("the controller refused MID 0060 (result subscription) rev " +
                        std::to_string(result_revision_) + ": error " + std::to_string(error.code) +
                        " (" + op_error_text(error.code) + ")",
                    EPROTO);
  }
  if (const auto reply = request(op::make(mid::kPsetSubscribe));
      reply->header.mid == mid::kCommandError &&
      parse_command_error(*reply).code != op_error::kPsetSubscriptionExists) {
    fault("the controller refused MID 0014 (Pset selected subscription): no Pset can be "
          "confirmed, the tool stays disabled");
  }
  const auto alarms = request(op::make(mid::kAlarmSubscribe));
  alarms_subscribed_ = alarms->header.mid == mid::kCommandAccepted;
  (void)reconnect;
  catch_up();
}

bool OpDriver::answers(const OpMessage& sent, const OpMessage& got) const {
  const int sent_mid = sent.header.mid;
  try {
    if (got.header.mid == mid::kCommandError) {
      return parse_command_error(got).mid == sent_mid;
    }
    switch (sent_mid) {
    case mid::kCommStart:
      return got.header.mid == mid::kCommStartAck;
    case mid::kKeepAlive:
      return got.header.mid == mid::kKeepAlive;
    case mid::kOldResultRequest:
      return got.header.mid == mid::kOldResult;
    default:
      return got.header.mid == mid::kCommandAccepted && parse_accepted_mid(got) == sent_mid;
    }
  } catch (const OpFormatError& e) {
    throw LinkError(std::string("malformed answer to ") + describe(sent) + ": " + e.what(), EPROTO);
  }
}

std::optional<OpMessage> OpDriver::request(OpMessage m) {
  return request(std::move(m), params_.max_resends, answer_timeout_);
}

std::optional<OpMessage> OpDriver::request(OpMessage m, int resends, TimeNs timeout) {
  const bool link_level = link_.link_level();
  // With link-level acks the keep-alive is answered by 9997 alone.
  const bool wants_reply = !(link_level && m.header.mid == mid::kKeepAlive);
  for (int attempt = 0; attempt <= resends; ++attempt) {
    link_.send(m);
    const TimeNs sent_at = now();
    if (!outstanding_since_) {
      outstanding_since_ = sent_at;
    }
    bool acked = !link_level;
    std::optional<OpMessage> reply;
    const TimeNs deadline = sent_at + timeout;
    while (now() < deadline) {
      for (const OpMessage& got : link_.receive(deadline, wake_fd_)) {
        if (link_level && got.header.mid == mid::kLinkAck) {
          if (parse_accepted_mid(got) == m.header.mid &&
              got.header.sequence == OpLink::ack_sequence(m.header.sequence)) {
            acked = true;
          }
          continue;
        }
        if (got.header.mid == mid::kLinkError) {
          const OpCommandError e = parse_link_error(got);
          throw LinkError("the controller answered MID " + op_digits(e.mid, 4) +
                              " with link error " + op_digits(e.code, 4) +
                              (e.code == link_error::kSequence ? " (sequence number)" : ""),
                          EPROTO);
        }
        if (!reply && wants_reply && answers(m, got)) {
          reply = got;
          continue;
        }
        dispatch(got);
      }
      vouch();
      if (acked && (reply || !wants_reply)) {
        outstanding_since_.reset();
        owner_.last_good_.store(now());
        return reply;
      }
    }
    if (attempt < resends) {
      std::fprintf(stderr, "toolctl: %s: no answer to %s within %s, resend %d of %d\n",
                   link_.endpoint().text.c_str(), describe(m).c_str(), ms_text(timeout).c_str(),
                   attempt + 1, resends);
    }
  }
  outstanding_since_.reset();
  throw LinkError("no answer to " + describe(m) + " within " + ms_text(timeout) + " after " +
                      std::to_string(resends) + " resend(s)",
                  ETIMEDOUT);
}

void OpDriver::vouch() {
  const TimeNs t = now();
  if (!outstanding_since_ || t - *outstanding_since_ < doubt_after_) {
    owner_.last_good_.store(t);
  }
}

void OpDriver::pump(TimeNs deadline) {
  for (const OpMessage& got : link_.receive(deadline, wake_fd_)) {
    if (got.header.mid == mid::kLinkError) {
      const OpCommandError e = parse_link_error(got);
      throw LinkError("the controller reports link error " + op_digits(e.code, 4) + " for MID " +
                          op_digits(e.mid, 4),
                      EPROTO);
    }
    dispatch(got);
  }
  vouch();
}

void OpDriver::send_ack(int ack_mid) {
  OpMessage ack = op::make(ack_mid);
  link_.send(ack);
}

void OpDriver::dispatch(const OpMessage& m) {
  const bool app_acks = !link_.link_level();
  try {
    switch (m.header.mid) {
    case mid::kResult: {
      OpTightening result;
      try {
        result = parse_result(m);
      } catch (const OpFormatError& e) {
        // Not acknowledged: the controller keeps it and resends; an engineer sees why.
        fault(std::string("MID 0061 rejected, not taken: ") + e.what());
        return;
      }
      if (app_acks) {
        send_ack(mid::kResultAck);
      }
      on_result(result, false);
      return;
    }
    case mid::kPsetSelected:
      pset_active_ = parse_pset_selected(m);
      pset_seen_since_select_ = true;
      if (app_acks) {
        send_ack(mid::kPsetSelectedAck);
      }
      publish_status(false);
      return;
    case mid::kAlarm: {
      const OpAlarm a = parse_alarm(m);
      if (app_acks) {
        send_ack(mid::kAlarmAck);
      }
      alarm_ = true;
      fault("controller alarm " + a.error_code + (a.tool_ready ? "" : ", tool not ready") +
            "; the tool stays disabled");
      publish_status(false);
      return;
    }
    case mid::kAlarmAcknowledged:
      if (app_acks) {
        send_ack(mid::kAlarmAcknowledgedAck);
      }
      alarm_ = false;
      publish_status(false);
      return;
    case mid::kAlarmStatus: {
      const OpAlarm a = parse_alarm_status(m);
      if (app_acks) {
        send_ack(mid::kAlarmStatusAck);
      }
      if (a.active && !alarm_) {
        fault("controller alarm " + a.error_code + " active; the tool stays disabled");
      }
      alarm_ = a.active;
      publish_status(false);
      return;
    }
    default:
      // Late answers to a request already resent, keep-alive echoes, MIDs not subscribed.
      return;
    }
  } catch (const OpFormatError& e) {
    fault("malformed " + describe(m) + ": " + e.what());
  }
}

void OpDriver::serve() {
  while (!stopping()) {
    const ToolController::Mailbox mailbox = owner_.take_mailbox();
    if (disable_due_) {
      disable_due_ = false;
      if (maybe_enabled_) {
        disable(0); // one rundown per enable: 0042 at once after the result
      }
    }
    apply(mailbox);
    TimeNs t = now();
    if (t - link_.last_sent() >= keep_alive_) {
      request(op::keep_alive());
      t = now();
    }
    TimeNs deadline = std::min(t + kIdleTick, link_.last_sent() + keep_alive_);
    if (prepared_ && !read_back_ok_ && !read_back_fault_sent_) {
      deadline = std::min(deadline, prepared_at_ + readback_timeout_);
    }
    if (!disable_due_) {
      pump(std::max(deadline, t + 1'000'000));
    }
  }
}

void OpDriver::end_safely() {
  const TimeNs timeout = std::min(answer_timeout_, from_ms(1000.0));
  try {
    if (link_.connected()) {
      request(op::disable_tool(), 0, timeout);
      request(op::comm_stop(), 0, timeout);
    }
  } catch (const LinkError& e) {
    std::fprintf(stderr, "toolctl: %s: stopping: %s\n", link_.endpoint().text.c_str(), e.what());
  }
  link_.close();
}

void OpDriver::apply(const ToolController::Mailbox& mailbox) {
  const ToolCommand& command = mailbox.command;
  const Target want{command.bolt, command.sequence_index, command.pset, command.torque_cnm};
  if (!command.enable || mailbox.disable_seen || want != disarmed_target_) {
    armed_ = true;
  }
  if (maybe_enabled_ && (!command.enable || want != prepared_target_ || !prepared_)) {
    if (now() >= retry_disable_at_) {
      disable(mailbox.posted_at);
    }
    if (maybe_enabled_) {
      return; // refused: no new Pset while the tool may run
    }
  }
  const bool has_target = command.enable || command.bolt != kNoBolt || command.pset != 0;
  if (!has_target) {
    read_back_ok_ = false;
    return;
  }
  if (want.pset < 0 || want.pset > 999) {
    if (!rejected_target_ || *rejected_target_ != want) {
      rejected_target_ = want;
      fault("Pset " + std::to_string(want.pset) + " for bolt " + std::to_string(want.bolt) +
            " is outside 0..999 (MID 0018 has 3 digits); tool stays disabled");
    }
    return;
  }
  const bool new_part = !mailbox.part_id.empty() && mailbox.part_id != sent_part_;
  if (!maybe_enabled_ && (!prepared_ || want != prepared_target_ || new_part)) {
    prepare(want, mailbox.part_id);
  }
  if (!read_back_ok_) {
    confirm_pset();
    if (!read_back_ok_) {
      return;
    }
  }
  if (command.enable && armed_ && !maybe_enabled_ && !alarm_ && !select_rejected_) {
    enable(mailbox.posted_at);
  }
}

void OpDriver::prepare(const Target& target, const std::string& part_id) {
  prepared_ = true;
  prepared_target_ = target;
  read_back_ok_ = false;
  read_back_fault_sent_ = false;
  select_rejected_ = false;
  // 1. 0042 disable (open-protocol.md, "A bolt, the fail-safe way").
  if (!disabled_confirmed_) {
    disable(0);
  }
  // 2. 0050 part id, so the controller's own results carry the part.
  if (!part_id.empty() && part_id != sent_part_) {
    sent_part_ = part_id;
    if (part_id.size() > 25) {
      fault("part id \"" + part_id + "\" is longer than MID 0050's 25 characters; not sent");
    } else if (const auto reply = request(op::vehicle_id(part_id));
               reply->header.mid == mid::kCommandError) {
      const OpCommandError e = parse_command_error(*reply);
      fault("the controller refused part id \"" + part_id + "\" (MID 0050): error " +
            std::to_string(e.code) + " (" + op_error_text(e.code) + ")");
    }
  }
  // 3. 0018 Pset, then 0015 with it.
  pset_seen_since_select_ = false;
  const auto reply = request(op::select_pset(target.pset));
  prepared_at_ = now();
  if (reply->header.mid == mid::kCommandError) {
    const OpCommandError e = parse_command_error(*reply);
    select_rejected_ = true;
    fault("the controller refused Pset " + std::to_string(target.pset) + " for bolt " +
          std::to_string(target.bolt) + " (MID 0018): error " + std::to_string(e.code) + " (" +
          op_error_text(e.code) + "); tool stays disabled");
  }
}

void OpDriver::confirm_pset() {
  if (!prepared_ || select_rejected_) {
    return;
  }
  if (pset_active_ == prepared_target_.pset) {
    read_back_ok_ = true;
    ToolPsetReadback readback;
    readback.t = now();
    readback.bolt = prepared_target_.bolt;
    readback.sequence_index = prepared_target_.sequence_index;
    readback.pset = prepared_target_.pset;
    readback.torque_cnm = prepared_target_.torque_cnm;
    readback.pset_active = pset_active_;
    // Open Protocol has no torque register: the Pset holds the torque. What the controller
    // tightens to is checked on every 0061 (target torque against the bolt's).
    readback.torque_readback_cnm = prepared_target_.torque_cnm;
    owner_.emit(readback);
    return;
  }
  if (now() - prepared_at_ >= readback_timeout_ && !read_back_fault_sent_) {
    read_back_fault_sent_ = true;
    fault("no MID 0015 with Pset " + std::to_string(prepared_target_.pset) + " within " +
          ms_text(readback_timeout_) + " of MID 0018 (last 0015: " + std::to_string(pset_active_) +
          ") for bolt " + std::to_string(prepared_target_.bolt) + "; tool stays disabled");
  }
}

void OpDriver::disable(TimeNs posted_at) {
  ToolEnableSent sent;
  sent.enable = false;
  sent.posted_at = posted_at;
  sent.bolt = prepared_target_.bolt;
  sent.sequence_index = prepared_target_.sequence_index;
  sent.pset = prepared_target_.pset;
  sent.torque_cnm = prepared_target_.torque_cnm;
  sent.sent_at = now();
  const auto reply = request(op::disable_tool());
  if (reply && reply->header.mid == mid::kCommandError) {
    const OpCommandError e = parse_command_error(*reply);
    retry_disable_at_ = now() + from_ms(1000.0);
    fault("the controller refused MID 0042 (disable tool): error " + std::to_string(e.code) + " (" +
          op_error_text(e.code) + "); the tool may still be enabled");
    return;
  }
  sent.confirmed_at = now();
  maybe_enabled_ = false;
  disabled_confirmed_ = true;
  owner_.emit(sent);
  publish_status(false);
}

void OpDriver::enable(TimeNs posted_at) {
  ToolEnableSent sent;
  sent.enable = true;
  sent.posted_at = posted_at;
  sent.bolt = prepared_target_.bolt;
  sent.sequence_index = prepared_target_.sequence_index;
  sent.pset = prepared_target_.pset;
  sent.torque_cnm = prepared_target_.torque_cnm;
  // From the moment 0043 leaves, the tool may run.
  maybe_enabled_ = true;
  disabled_confirmed_ = false;
  run_target_ = prepared_target_;
  sent.sent_at = now();
  const auto reply = request(op::enable_tool());
  if (reply && reply->header.mid == mid::kCommandError) {
    const OpCommandError e = parse_command_error(*reply);
    armed_ = false;
    disarmed_target_ = prepared_target_;
    run_target_.reset();
    fault("the controller refused MID 0043 (enable tool): error " + std::to_string(e.code) + " (" +
          op_error_text(e.code) + ")");
    return; // maybe_enabled_ stays: the next turn sends 0042
  }
  sent.confirmed_at = now();
  owner_.emit(sent);
  publish_status(false);
}

void OpDriver::catch_up() {
  const auto latest_reply = request(op::old_result_request(0));
  if (!latest_reply || latest_reply->header.mid != mid::kOldResult) {
    if (!last_tightening_id_) {
      last_tightening_id_ = 0; // no result in the controller yet
    }
    return;
  }
  OpTightening latest;
  try {
    latest = parse_old_result(*latest_reply);
  } catch (const OpFormatError& e) {
    fault(std::string("MID 0065 rejected: ") + e.what());
    return;
  }
  if (!last_tightening_id_) {
    last_tightening_id_ = latest.tightening_id; // the first link: a baseline, not a result
    return;
  }
  const std::int64_t last = *last_tightening_id_;
  if (latest.tightening_id <= last) {
    return;
  }
  std::int64_t first = last + 1;
  if (latest.tightening_id - first >= kCatchUpWindow) {
    first = latest.tightening_id - kCatchUpWindow + 1;
    fault("results " + std::to_string(last + 1) + ".." + std::to_string(first - 1) +
          " done while the link was down are missing (beyond the catch-up window of " +
          std::to_string(kCatchUpWindow) + ")");
  }
  for (std::int64_t id = first; id < latest.tightening_id; ++id) {
    const auto reply = request(op::old_result_request(id));
    if (reply && reply->header.mid == mid::kOldResult) {
      try {
        on_result(parse_old_result(*reply), true);
        continue;
      } catch (const OpFormatError& e) {
        fault("result " + std::to_string(id) + " (MID 0065) rejected: " + e.what());
        continue;
      }
    }
    fault("result " + std::to_string(id) +
          " done while the link was down is missing: the controller does not have it (MID 0064)");
  }
  on_result(latest, true);
}

void OpDriver::on_result(const OpTightening& r, bool caught_up) {
  if (!caught_up && reported_on_link_ == r.tightening_id) {
    return; // a resend of a result already taken (its ack was lost): acked again, not reported
  }
  reported_on_link_ = r.tightening_id;
  if (maybe_enabled_) {
    disable_due_ = true;
  }
  ToolResult result;
  result.t = now();
  if (run_target_) {
    result.bolt = run_target_->bolt;
    result.sequence_index = run_target_->sequence_index;
    disarmed_target_ = *run_target_;
    if (!caught_up && r.torque_target_cnm != run_target_->torque_cnm) {
      fault("configuration fault: Pset " + std::to_string(r.pset) + " tightens to " +
            std::to_string(r.torque_target_cnm) + " cN·m, bolt " +
            std::to_string(run_target_->bolt) + " needs " +
            std::to_string(run_target_->torque_cnm) + " cN·m");
    }
  } else {
    disarmed_target_ = prepared_target_;
  }
  result.result_seq = static_cast<std::uint32_t>(r.tightening_id & 0xFFFFFFFF);
  result.ok = r.ok;
  result.torque_status = r.torque_status;
  result.angle_status = r.angle_status;
  result.final_torque_cnm = r.torque_cnm;
  result.final_angle_ddeg = r.angle_deg * 10;
  result.result_pset = r.pset;
  result.tightening_id = std::to_string(r.tightening_id);
  result.caught_up = caught_up;
  last_tightening_id_ = r.tightening_id;
  run_target_.reset();
  armed_ = false;
  prepared_ = false;
  owner_.emit(result);
  publish_status(false);
}

void OpDriver::publish_status(bool force) {
  ToolStatus s;
  s.t = now();
  s.ready = owner_.link_up_.load() && !alarm_;
  s.running = false; // Open Protocol reports a rundown by its result only
  s.fault = alarm_;
  s.enabled_echo = maybe_enabled_;
  s.pset_active = pset_active_;
  s.result_seq = static_cast<std::uint32_t>(last_tightening_id_.value_or(0) & 0xFFFFFFFF);
  namespace bit = status_bit;
  s.word = static_cast<std::uint16_t>((s.ready ? bit::kReady : 0) | (s.fault ? bit::kFault : 0) |
                                      (s.enabled_echo ? bit::kEnabledEcho : 0));
  const bool changed = !status_known_ || s.word != status_.word ||
                       s.pset_active != status_.pset_active || s.result_seq != status_.result_seq;
  status_ = s;
  status_known_ = true;
  if (changed || force) {
    owner_.emit(s);
  }
}

void OpDriver::fault(const std::string& what) {
  ToolFault f;
  f.t = now();
  f.last_good = owner_.last_good_.load();
  f.what = link_.endpoint().text + ": " + what;
  owner_.emit(f);
}

} // namespace fastrack::toolctl::detail
