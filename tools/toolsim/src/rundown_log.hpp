// The simulator's log: one JSON object a line, flushed at once, so a test can read what ran
// and what was refused while the simulator is still running (internal).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <string_view>

namespace fastrack::toolsim {

/// One rundown that ran, or one attempt that did not.
struct RundownRecord {
  std::uint32_t result_seq = 0;
  int bolt_index = 0;
  int pset = 0;
  std::int32_t torque_target_cnm = 0;
  bool ok = false;
  std::int32_t final_torque_cnm = 0;
  std::int32_t final_angle_ddeg = 0;
  int error_code = 0;
};

class RundownLog {
public:
  explicit RundownLog(const std::filesystem::path& path); ///< empty path: log nothing
  void rundown(const RundownRecord& r);
  void refused(bool requested_ok, const std::string& reason, int bolt_index, int pset);
  void watchdog_timeout(std::uint16_t watchdog, bool was_running);
  /// A change of TOOL_ENABLE as the controller sees it (a write, or its watchdog).
  void enable(bool on, int bolt_index, int pset);
  /// Any other line: `fields` is empty or starts with a comma (",\"k\":v,...").
  /// Thread-safe, as every writer here: the replay adds its lines from its own thread.
  void write(std::string_view event, std::string_view fields);

private:
  std::mutex mutex_;
  std::ofstream out_;
};

} // namespace fastrack::toolsim
