// imu.log (wire.md §4): the serial bytes as they came, one chunk a line:
//   (1700000000.123456) rx CB3F9D…
// seconds with exactly 6 decimals, direction `rx` (device -> host) or `tx` (host ->
// device), uppercase hex (lowercase accepted on input). Streamed line by line.
#pragma once

#include <fastrack/core/time.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <vector>

namespace fastrack::session {

struct ImuLogChunk {
  TimeNs t = 0;
  bool tx = false; ///< true: bytes the host sent
  std::vector<std::uint8_t> bytes;
};

class ImuLogReader {
public:
  /// Throws SessionError when the file cannot be opened.
  explicit ImuLogReader(const std::filesystem::path& path);
  /// Reads the next chunk; false at the end. A malformed line throws SessionError
  /// naming file, line and column. Empty lines are allowed and carry nothing.
  bool next(ImuLogChunk& chunk);
  std::size_t line() const { return line_; } ///< line number of the last chunk read
  const std::filesystem::path& path() const { return path_; }

private:
  std::filesystem::path path_;
  std::ifstream in_;
  std::string text_;
  std::size_t line_ = 0;
};

/// Parses one imu.log line (no newline) into `chunk`; throws SessionError(file, line, ...).
void parse_imu_log_line(std::string_view text, ImuLogChunk& chunk,
                        const std::filesystem::path& file, std::size_t line);
/// Appends one line (no newline).
void append_imu_log_line(std::string& out, TimeNs t, bool tx, std::span<const std::uint8_t> bytes);

class ImuLogWriter {
public:
  /// Creates or truncates the file; throws SessionError when it cannot.
  explicit ImuLogWriter(const std::filesystem::path& path);
  /// One line per call; an empty span writes nothing.
  void write(TimeNs t, bool tx, std::span<const std::uint8_t> bytes);
  void flush();

private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::string line_;
};

} // namespace fastrack::session
