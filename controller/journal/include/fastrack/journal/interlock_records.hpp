// Journal rows from the interlock's events, so stationd records exactly what
// the interlock decided.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/interlock/events.hpp>
#include <fastrack/journal/records.hpp>

#include <optional>
#include <string>

namespace fastrack::journal {

/// The fastening row of a FasteningResult event that the interlock attributed
/// to a sequence position (event.result.attributed); `identified_by` names the
/// tracker. Throws std::invalid_argument for any other event.
FasteningRecord fastening_record(const interlock::Event& event, const config::Station& station,
                                 std::int64_t cycle, const std::string& identified_by);

/// The event row of any interlock event (kind, bolts by id, describe() text).
EventRecord event_record(const interlock::Event& event, const config::Station& station,
                         std::optional<std::int64_t> cycle);

} // namespace fastrack::journal
