// The wall-clock time stamp of the virtual devices' JSON-lines logs: seconds since the
// epoch with microseconds ("1734400000.123456"), as in the session logs (wire.md §4), so
// tests can set the tool log and the replay's fault lines beside each other.
#pragma once

#include <chrono>
#include <string>

namespace fastrack::toolsim {

/// Now, as "SECONDS.MICROS".
std::string wall_seconds_now();
/// `at`, as "SECONDS.MICROS".
std::string wall_seconds(std::chrono::system_clock::time_point at);

} // namespace fastrack::toolsim
