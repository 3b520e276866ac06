#include <fastrack/interlock/describe.hpp>
#include <fastrack/journal/interlock_records.hpp>

#include <stdexcept>

namespace fastrack::journal {

FasteningRecord fastening_record(const interlock::Event& event, const config::Station& station,
                                 std::int64_t cycle, const std::string& identified_by) {
  if (event.kind != interlock::EventKind::FasteningResult || !event.result.attributed) {
    throw std::invalid_argument(std::string("journal: a ") + interlock::to_string(event.kind) +
                                " event is not an attributed fastening result");
  }
  const interlock::ResultRecord& r = event.result;
  FasteningRecord f;
  f.cycle = cycle;
  f.bolt = interlock::bolt_id(station, event.bolt_due);
  f.sequence_index = event.sequence_index;
  f.attempt = r.attempt;
  f.pset = r.pset;
  f.torque_target_cnm = r.torque_target_cnm;
  f.ok = r.ok;
  f.final_torque_cnm = r.final_torque_cnm;
  f.final_angle_ddeg = r.final_angle_ddeg;
  f.tip = {event.tip.x(), event.tip.y(), event.tip.z()};
  f.identified_by = identified_by;
  f.confidence = event.confidence;
  f.time = event.t;
  return f;
}

EventRecord event_record(const interlock::Event& event, const config::Station& station,
                         std::optional<std::int64_t> cycle) {
  EventRecord e;
  e.cycle = cycle;
  e.time = event.t;
  e.kind = interlock::to_string(event.kind);
  e.bolt_at = interlock::bolt_id(station, event.bolt_at);
  e.bolt_due = interlock::bolt_id(station, event.bolt_due);
  e.message = interlock::describe(event, station);
  return e;
}

} // namespace fastrack::journal
