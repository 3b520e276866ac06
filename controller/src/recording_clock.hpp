// Wall-clock dates for what stationd writes down (journal rows, recorded logs).
#pragma once

#include <fastrack/fusion/types.hpp>

namespace fastrack::controller {

/// Maps host-clock times (fastrack/protocol/host_clock.hpp) to wall-clock ns:
/// one offset taken at start-up, so recorded times stay monotonic (an NTP step
/// during a shift does not reorder imu.log against can.log) and still read as
/// dates. Under a replay's time scale the dates run in session time from start-up.
class RecordingClock {
public:
  RecordingClock();
  TimeNs to_wall(TimeNs host) const { return host + offset_; }

private:
  TimeNs offset_ = 0;
};

} // namespace fastrack::controller
