// The station's one clock: CLOCK_MONOTONIC in ns, the clock every driver
// stamps its samples with (std::chrono::steady_clock on Linux).
#pragma once

#include <fastrack/fusion/types.hpp>

#include <chrono>

namespace fastrack::controller {

inline TimeNs steady_now() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// Maps steady-clock times to wall-clock seconds for recorded logs: one offset
/// taken at start-up, so recorded times stay monotonic (an NTP step during a
/// shift does not reorder imu.log against can.log) and still read as dates.
class RecordingClock {
public:
  RecordingClock();
  TimeNs to_wall(TimeNs steady) const { return steady + offset_; }

private:
  TimeNs offset_ = 0;
};

} // namespace fastrack::controller
