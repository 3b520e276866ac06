// The one clock of a replay (wire.md §1 "Virtual 3DM-GX2"): session time runs from
// the session's first record, at `speed` times real time, from the moment the replay
// starts. Every device of the replay asks it; none keeps its own.
#pragma once

#include <fastrack/core/time.hpp>

#include <chrono>

namespace fastrack::replay {

class ReplayClock {
public:
  using WallTime = std::chrono::steady_clock::time_point;

  /// Session time `session_start` is now; `speed` > 0 (1 = real time).
  ReplayClock(TimeNs session_start, double speed);

  /// Session time `session_start` is now again (the replay waited for its host).
  void restart();

  TimeNs session_now() const;
  /// Steady-clock instant at which session time `t` falls due.
  WallTime wall_at(TimeNs t) const;
  double speed() const { return speed_; }
  TimeNs session_start() const { return session_start_; }

private:
  TimeNs session_start_;
  double speed_;
  WallTime started_;
};

} // namespace fastrack::replay
