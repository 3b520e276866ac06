// What the tightening-tool controller reported, as the tracker takes it
// (wire.md §4 tool.log; stationd from drivers/toolctl). The controller knows
// exactly when a rundown starts (RUNNING rises) and ends (its result): where it
// says so, that defines the fastening (fusion's rundown_arbiter.hpp).
#pragma once

#include <fastrack/core/track_state.hpp>

namespace fastrack {

enum class ToolRunKind {
  LinkUp,   ///< the controller answers
  LinkDown, ///< it stopped answering: no more reports until LinkUp
  Enabled,  ///< its own echo: the tool may run (bolt: the bolt the interlock enabled)
  Disabled, ///< its own echo: the tool may not run
  Running,  ///< a rundown started (RUNNING rose)
  Result,   ///< a rundown ended, with its result
};

struct ToolRunEvent {
  TimeNs t = 0; ///< on the samples' clock
  ToolRunKind kind = ToolRunKind::LinkUp;
  BoltIndex bolt = kNoBolt; ///< Enabled / Running / Result: the bolt enabled, if known
  bool ok = false;          ///< Result
  double torque_nm = 0.0;   ///< Result
  double angle_deg = 0.0;   ///< Result
  int pset = 0;             ///< Result
};

} // namespace fastrack
