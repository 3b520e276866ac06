// Text for an interlock event (journal message, status page, logs). Allocates;
// call it off the hot path.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/interlock/events.hpp>

#include <string>

namespace fastrack::interlock {

/// Bolt id for an index into station.bolts, "" for kNoBolt or out of range.
std::string bolt_id(const config::Station& station, BoltIndex bolt);

/// One line, e.g. "Blocked: tip at B4, due B1 (position 1 of 5)".
std::string describe(const Event& event, const config::Station& station);

} // namespace fastrack::interlock
