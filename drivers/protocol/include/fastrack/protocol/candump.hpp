// One line of a can-utils `candump -l` log, parsed and formatted exactly:
//   (1700000000.123456) can0 291#40E20100
// Ids: 3 hex digits (standard), 8 hex digits (extended, or an error frame when
// CAN_ERR_FLAG 0x20000000 is set, e.g. 20000080#0000000000000000). Data: up to 8 bytes
// as hex pairs (can-utils' optional '.' separators are accepted on input), none for
// DLC 0 (`080#`). RTR: `123#R`, or `123#R5` with the requested length (can-utils'
// newer form). Timestamps: seconds '.' exactly six digits of microseconds, parsed
// into integer ns without floating point.
#pragma once

#include <fastrack/core/time.hpp>
#include <fastrack/protocol/can_frame.hpp>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fastrack::protocol {

/// A malformed line: `column()` is the 1-based byte offset in the line where the
/// problem is, `expected()` says what should have been there.
class CandumpParseError : public std::runtime_error {
public:
  CandumpParseError(std::size_t column, std::string expected);
  std::size_t column() const { return column_; }
  const std::string& expected() const { return expected_; }

private:
  std::size_t column_;
  std::string expected_;
};

struct CandumpRecord {
  TimeNs t = 0;
  std::string iface;
  CanFrame frame;
};

/// Parses `(SECONDS.MICROS)` starting at text[pos]; on success pos is just after ')'.
/// Throws CandumpParseError (column = pos + 1 of the offending byte).
TimeNs parse_log_timestamp(std::string_view text, std::size_t& pos);
/// Appends `(SSSSSSSSSS.UUUUUU)` (seconds zero-padded to 10 digits like candump; t is
/// truncated to whole µs). Throws std::invalid_argument for t < 0.
void append_log_timestamp(std::string& out, TimeNs t);

/// Parses a frame in can-utils notation (`291#40E20100`), the whole of `text`.
/// `column_base` is added to reported columns (the frame's offset in its line).
CanFrame parse_can_frame(std::string_view text, std::size_t column_base = 0);
/// Appends the frame in candump's notation (uppercase hex).
void append_can_frame(std::string& out, const CanFrame& frame);

/// One whole line (no trailing newline; a trailing '\r' is an error).
CandumpRecord parse_candump_line(std::string_view line);
/// Appends one line without a newline.
void append_candump_line(std::string& out, TimeNs t, std::string_view iface, const CanFrame& frame);
std::string format_candump_line(TimeNs t, std::string_view iface, const CanFrame& frame);

} // namespace fastrack::protocol
