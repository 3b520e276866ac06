// The tool controller's reports as the tracker takes them (ToolRunEvent)
// and as tool.log records them (wire.md §4): the edges of its STATUS_WORD
// (RUNNING rises: a rundown started; ENABLED_ECHO: its own enable), its results
// and its link. Any tool-controller backend that reports toolctl events (Modbus
// now; Open Protocol: 0061 as ToolResult, its tool-running state as
// ToolStatus::running, 0043/0042 acknowledged as enabled_echo) feeds the same.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/core/tool_run_event.hpp>
#include <fastrack/session/tool_log.hpp>
#include <fastrack/toolctl/tool_events.hpp>

#include <vector>

namespace fastrack::controller {

struct ToolRunReport {
  std::optional<ToolRunEvent> event; ///< for the tracker (none for a Pset change)
  session::ToolLogRecord record;     ///< for tool.log (t on the host clock)
};

class ToolRunFeed {
public:
  explicit ToolRunFeed(const config::Station& station)
      : station_(station) {}
  /// What `event` reports, appended to `out` (nothing for events that report no change).
  /// `enabled_bolt`: the bolt of the interlock's current command (kNoBolt if none).
  void take(const toolctl::ToolEvent& event, BoltIndex enabled_bolt,
            std::vector<ToolRunReport>& out);

private:
  void add(TimeNs t, session::ToolLogEvent kind, BoltIndex bolt, std::vector<ToolRunReport>& out,
           session::ToolLogRecord record = {});

  const config::Station& station_;
  bool have_status_ = false;
  bool running_ = false;
  bool enabled_ = false;
  int pset_active_ = -1;
};

} // namespace fastrack::controller
