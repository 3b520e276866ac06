#include "host_clock.hpp"

namespace fastrack::controller {

RecordingClock::RecordingClock() {
  const TimeNs wall = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  offset_ = wall - steady_now();
}

} // namespace fastrack::controller
