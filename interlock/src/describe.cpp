#include <fastrack/interlock/describe.hpp>

#include <cstdio>

namespace fastrack::interlock {

std::string bolt_id(const config::Station& station, BoltIndex bolt) {
  if (bolt < 0 || static_cast<std::size_t>(bolt) >= station.bolts.size()) {
    return {};
  }
  return station.bolts[static_cast<std::size_t>(bolt)].id;
}

namespace {

std::string position_text(const Event& e, const config::Station& station) {
  if (e.sequence_index < 0) {
    return {};
  }
  return " (position " + std::to_string(e.sequence_index + 1) + " of " +
         std::to_string(station.sequence.size()) + ")";
}

std::string result_text(const ResultRecord& r) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s, %.2f N·m, %.1f°, pset %d, attempt %d", r.ok ? "OK" : "NOK",
                static_cast<double>(r.final_torque_cnm) / 100.0,
                static_cast<double>(r.final_angle_ddeg) / 10.0, r.pset, r.attempt);
  return buf;
}

} // namespace

std::string describe(const Event& e, const config::Station& station) {
  std::string s = to_string(e.kind);
  const std::string due = bolt_id(station, e.bolt_due);
  const std::string at = bolt_id(station, e.bolt_at);
  switch (e.kind) {
  case EventKind::CycleStarted:
  case EventKind::CycleCompleted:
  case EventKind::CycleAborted:
    s += std::string(": by ") + to_string(e.source);
    if (!due.empty()) {
      s += ", due " + due + position_text(e, station);
    }
    break;
  case EventKind::PsetRequested:
  case EventKind::PsetConfirmed:
  case EventKind::Enabled:
  case EventKind::RundownStarted:
    s += ": " + due + position_text(e, station);
    break;
  case EventKind::Disabled:
    s += std::string(": ") + to_string(e.reason);
    if (!due.empty()) {
      s += ", due " + due + position_text(e, station);
    }
    break;
  case EventKind::FasteningResult:
    s += ": " + (at.empty() ? std::string("no bolt") : at) + " " + result_text(e.result);
    if (!e.result.attributed) {
      s += ", not attributed to the sequence";
    } else if (e.result.tool_ok && !e.result.ok) {
      s += ", tool OK but Pset " + std::to_string(e.result.pset) + " is not the requested " +
           std::to_string(e.result.requested_pset);
    }
    break;
  case EventKind::Reworked:
    s += ": " + at + " loosened with rework Pset " + std::to_string(e.result.requested_pset) +
         " after NOK " + std::to_string(e.result.attempt) + ": " + (e.result.ok ? "OK" : "NOK") +
         (e.result.ok ? ", the retry follows with its own Pset" : ", loosen again");
    break;
  case EventKind::Blocked:
    s += ": tip at " + at + ", due " + due + position_text(e, station);
    break;
  case EventKind::Alarm:
  case EventKind::AlarmAcknowledged:
    s += std::string(": ") + to_string(e.alarm);
    if (!due.empty()) {
      s += ", due " + due + position_text(e, station);
    }
    break;
  case EventKind::Fault:
  case EventKind::FaultCleared:
    s += std::string(": ") + to_string(e.fault);
    break;
  case EventKind::BoltSkipped:
    s += ": " + due + position_text(e, station) + " left unfastened";
    break;
  case EventKind::LateWarning:
    s += std::string(": ") + to_string(e.fault) + " for one check (a second one faults)";
    break;
  case EventKind::AnchorNeeded:
    s += ": cycle resumed after a restart; re-seat the tool in its holder";
    if (e.bolt_at != kNoBolt) {
      s += " or touch " + at + ", the last bolt done";
    }
    s += ", due " + due + position_text(e, station);
    break;
  case EventKind::Anchored:
    s += std::string(": by ") + (e.source == CycleSource::Holder ? "the holder" : "bolt " + at) +
         ", due " + due + position_text(e, station);
    break;
  }
  return s;
}

} // namespace fastrack::interlock
