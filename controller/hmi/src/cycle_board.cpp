#include <fastrack/hmi/cycle_board.hpp>
#include <fastrack/interlock/describe.hpp>

#include <algorithm>

namespace fastrack::hmi {

namespace {

// The disable reasons in the operator's words (the interlock's names are for the log).
std::string blocked_words(const interlock::Event& e, const config::Station& station,
                          bool at_is_done) {
  const std::string at = interlock::bolt_id(station, e.bolt_at);
  const std::string due = interlock::bolt_id(station, e.bolt_due);
  if (at_is_done) {
    return "Tool at " + at + ": already fastened. Go to " + due;
  }
  bool in_sequence = false;
  for (const auto& id : station.sequence) {
    in_sequence = in_sequence || id == at;
  }
  if (!in_sequence) {
    return "Tool at " + at + ": not fastened at this station. Go to " + due;
  }
  return "Tool at " + at + ": out of sequence. Go to " + due;
}

std::string alarm_words(interlock::AlarmKind a, const std::string& due) {
  using A = interlock::AlarmKind;
  switch (a) {
  case A::NokLimit:
    return "NOK too many times at " + due + ": check the joint, then acknowledge";
  case A::Bypass:
    return "Fastening detected while the tool was disabled (bypass?)";
  case A::RunningDisabled:
    return "The tool ran while disabled";
  case A::None:
    break;
  }
  return {};
}

} // namespace

CycleBoard::CycleBoard(const config::Station& station)
    : station_(station)
    , nok_(station.sequence.size(), 0)
    , attempts_(station.sequence.size(), 0)
    , ok_bolt_(station.bolts.size(), 0) {}

void CycleBoard::observe(const interlock::Event& e) {
  using K = interlock::EventKind;
  switch (e.kind) {
  case K::CycleStarted:
    if (e.source != interlock::CycleSource::Resume) {
      std::fill(nok_.begin(), nok_.end(), 0);
      std::fill(attempts_.begin(), attempts_.end(), 0);
      std::fill(ok_bolt_.begin(), ok_bolt_.end(), 0);
      last_result_ = ResultView{};
    }
    break;
  case K::FasteningResult:
    if (e.result.attributed) {
      ResultView r;
      r.valid = true;
      r.bolt = interlock::bolt_id(station_, e.bolt_due);
      r.ok = e.result.ok;
      r.torque_nm = static_cast<double>(e.result.final_torque_cnm) / 100.0;
      r.target_nm = static_cast<double>(e.result.torque_target_cnm) / 100.0;
      r.angle_deg = static_cast<double>(e.result.final_angle_ddeg) / 10.0;
      r.pset = e.result.pset;
      r.attempt = e.result.attempt;
      restore(e.sequence_index, e.bolt_due, r);
    }
    break;
  case K::Blocked:
    ++blocked_.count;
    blocked_.bolt_at = interlock::bolt_id(station_, e.bolt_at);
    blocked_.bolt_due = interlock::bolt_id(station_, e.bolt_due);
    blocked_.reason =
        blocked_words(e, station_,
                      e.bolt_at >= 0 && static_cast<std::size_t>(e.bolt_at) < ok_bolt_.size() &&
                          ok_bolt_[static_cast<std::size_t>(e.bolt_at)] != 0);
    blocked_at_ = e.t;
    break;
  case K::Alarm:
    alarm_text_ = alarm_words(e.alarm, interlock::bolt_id(station_, e.bolt_due));
    break;
  case K::AlarmAcknowledged:
    alarm_text_.clear();
    break;
  default:
    break;
  }
}

void CycleBoard::restore(int p, int bolt, const ResultView& result) {
  if (p >= 0 && static_cast<std::size_t>(p) < nok_.size()) {
    ++attempts_[static_cast<std::size_t>(p)];
    if (!result.ok) {
      ++nok_[static_cast<std::size_t>(p)];
    }
  }
  if (result.ok && bolt >= 0 && static_cast<std::size_t>(bolt) < ok_bolt_.size()) {
    ok_bolt_[static_cast<std::size_t>(bolt)] = 1;
  }
  last_result_ = result;
}

void CycleBoard::fill(Snapshot& s, std::span<const std::uint8_t> done, int due_position,
                      std::int64_t now) const {
  s.bolts.resize(station_.sequence.size());
  for (std::size_t i = 0; i < station_.sequence.size(); ++i) {
    BoltView& b = s.bolts[i];
    b.id = station_.sequence[i];
    const std::uint8_t d = i < done.size() ? done[i] : 0;
    b.state = d == 1        ? BoltState::Ok
              : d == 2      ? BoltState::Skipped
              : nok_[i] > 0 ? BoltState::Nok
                            : BoltState::Pending;
    b.due = static_cast<int>(i) == due_position;
    b.nok = nok_[i];
    b.attempts = attempts_[i];
  }
  s.last_result = last_result_;
  s.blocked = blocked_;
  s.blocked.age_s = blocked_.count == 0 ? -1.0 : static_cast<double>(now - blocked_at_) / 1e9;
  s.alarm_text = alarm_text_;
}

} // namespace fastrack::hmi
