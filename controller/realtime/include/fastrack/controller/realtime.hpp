// Real-time scheduling for stationd's event loop (issue 12): SCHED_FIFO at a modest
// priority for the thread that decides enable, and locked memory so that no page fault
// stalls it. Not getting either is a warning, not a failure: the daemon still runs, with
// the staleness debounce as its margin.
#pragma once

#include <string>

namespace fastrack::controller {

struct RealtimeOutcome {
  bool scheduled = false; ///< SCHED_FIFO granted to the calling thread
  bool locked = false;    ///< mlockall granted
  std::string text;       ///< one log line saying what was asked and what was granted
};

/// SCHED_FIFO at `priority` (1..99; 0 asks for nothing) for the calling thread, then
/// mlockall. Threads created afterwards inherit the policy; see normal_priority().
RealtimeOutcome request_realtime(int priority);

/// Back to SCHED_OTHER for the calling thread: every thread off the enable path (journal and
/// log writers, the plant publisher, the HMI server) calls it first.
void normal_priority();

} // namespace fastrack::controller
