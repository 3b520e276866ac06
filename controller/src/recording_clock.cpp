#include "recording_clock.hpp"

#include <fastrack/core/host_clock.hpp>

#include <chrono>

namespace fastrack::controller {

RecordingClock::RecordingClock() {
  const TimeNs wall = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  offset_ = wall - host_clock::now();
}

} // namespace fastrack::controller
