// tool.log (wire.md §4): what the tool controller reported, one JSON object a
// line, in time order, `t` on the logs' clock (seconds, 6 decimals). Events:
// enabled / disabled (the controller's own echo), pset, running (a rundown
// started), result (ok, torque_nm, angle_deg, pset, optional tightening_id), link
// (up). Extra keys are allowed and ignored — except `bolt` (the id of the bolt the
// station had enabled), which this writer adds and this reader keeps.
#pragma once

#include <fastrack/core/tool_run_event.hpp>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>

namespace fastrack::session {

enum class ToolLogEvent { Enabled, Disabled, Pset, Running, Result, Link };

/// The `event` value of wire.md §4 for e.
std::string_view tool_log_event_name(ToolLogEvent e);

struct ToolLogRecord {
  TimeNs t = 0; ///< logs' clock, ns (µs resolution on the wire)
  ToolLogEvent event = ToolLogEvent::Link;
  int pset = 0;                             ///< pset (active Pset), result
  bool ok = false;                          ///< result
  double torque_nm = 0.0;                   ///< result
  double angle_deg = 0.0;                   ///< result
  std::optional<std::string> tightening_id; ///< result, optional
  bool up = false;                          ///< link
  std::string bolt; ///< extra key: the bolt id enabled (enabled, running, result), or empty
};

class ToolLogReader {
public:
  /// Opens the file; throws SessionError (line 0) if it cannot.
  explicit ToolLogReader(const std::filesystem::path& path);
  /// Next record; false at the end. Blank lines are skipped. A line that is not a JSON
  /// object, lacks a key, has a key of the wrong type, an unknown event, or a t before
  /// the previous line's throws SessionError naming the line, the column (JSON syntax
  /// errors: the byte) and the field.
  bool next(ToolLogRecord& record);
  std::size_t line() const { return line_; }
  const std::filesystem::path& path() const { return path_; }

private:
  std::filesystem::path path_;
  std::ifstream in_;
  std::string text_;
  std::size_t line_ = 0;
  TimeNs last_t_ = 0;
  bool have_last_ = false;
};

class ToolLogWriter {
public:
  /// Creates (truncates) the file; throws SessionError if it cannot.
  explicit ToolLogWriter(const std::filesystem::path& path);
  /// One line, flushed at once (a live recording is readable while it grows).
  void write(const ToolLogRecord& record);

private:
  std::filesystem::path path_;
  std::ofstream out_;
};

/// The record as the tracker takes it. `bolt_index` maps a bolt id to its index
/// (kNoBolt when unknown or empty). Returns nothing for `pset`, which the tracker
/// does not use.
template <class BoltIndexOf>
std::optional<ToolRunEvent> to_run_event(const ToolLogRecord& r, BoltIndexOf bolt_index) {
  ToolRunEvent e;
  e.t = r.t;
  e.bolt = r.bolt.empty() ? kNoBolt : bolt_index(r.bolt);
  switch (r.event) {
  case ToolLogEvent::Enabled:
    e.kind = ToolRunKind::Enabled;
    break;
  case ToolLogEvent::Disabled:
    e.kind = ToolRunKind::Disabled;
    break;
  case ToolLogEvent::Pset:
    return std::nullopt;
  case ToolLogEvent::Running:
    e.kind = ToolRunKind::Running;
    break;
  case ToolLogEvent::Result:
    e.kind = ToolRunKind::Result;
    e.ok = r.ok;
    e.torque_nm = r.torque_nm;
    e.angle_deg = r.angle_deg;
    e.pset = r.pset;
    break;
  case ToolLogEvent::Link:
    e.kind = r.up ? ToolRunKind::LinkUp : ToolRunKind::LinkDown;
    break;
  }
  return e;
}

} // namespace fastrack::session
