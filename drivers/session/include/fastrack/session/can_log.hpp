// can.log (wire.md §4): can-utils `candump -l` lines, streamed line by line.
#pragma once

#include <fastrack/core/time.hpp>
#include <fastrack/protocol/can_frame.hpp>
#include <fastrack/protocol/candump.hpp>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace fastrack::session {

using CanLogRecord = protocol::CandumpRecord; ///< t, iface, frame

class CanLogReader {
public:
  explicit CanLogReader(const std::filesystem::path& path);
  /// Next record; false at the end. A malformed line throws SessionError
  /// ("FILE:LINE, column N: expected ..."). Empty lines are allowed and carry nothing.
  bool next(CanLogRecord& record);
  std::size_t line() const { return line_; }
  const std::filesystem::path& path() const { return path_; }

private:
  std::filesystem::path path_;
  std::ifstream in_;
  std::string text_;
  std::size_t line_ = 0;
};

class CanLogWriter {
public:
  explicit CanLogWriter(const std::filesystem::path& path);
  void write(TimeNs t, std::string_view iface, const protocol::CanFrame& frame);
  void write(const CanLogRecord& record) { write(record.t, record.iface, record.frame); }
  void flush();

private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::string line_;
};

} // namespace fastrack::session
