// One monotonic clock in nanoseconds (architecture.md): the session clock in
// replays and evaluations (the logs' timestamps), the host's steady clock in stationd.
#pragma once

#include <cstdint>

namespace fastrack {

using TimeNs = std::int64_t;

inline constexpr double kNsPerSecond = 1e9;
inline constexpr double seconds(TimeNs t) {
  return static_cast<double>(t) / kNsPerSecond;
}
inline constexpr TimeNs from_seconds(double s) {
  return static_cast<TimeNs>(s * kNsPerSecond);
}

} // namespace fastrack
