// can-utils `candump -l` lines (see candump.hpp for the grammar).
#include <fastrack/protocol/candump.hpp>

#include <array>
#include <cstdint>
#include <limits>

namespace fastrack::protocol {

namespace {

constexpr std::uint32_t kErrFlag = 0x20000000U; // CAN_ERR_FLAG
constexpr std::uint32_t kEffMask = 0x1FFFFFFFU; // CAN_EFF_MASK (= CAN_ERR_MASK)
constexpr std::uint32_t kSffMask = 0x7FFU;
constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') {
    return c - '0';
  }
  if (c >= 'A' && c <= 'F') {
    return c - 'A' + 10;
  }
  if (c >= 'a' && c <= 'f') {
    return c - 'a' + 10;
  }
  return -1;
}

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

std::string describe(std::string_view text, std::size_t pos) {
  if (pos >= text.size()) {
    return "end of line";
  }
  const char c = text[pos];
  if (c >= 0x21 && c <= 0x7E) {
    return std::string("'") + c + "'";
  }
  const auto u = static_cast<unsigned char>(c);
  return std::string("byte 0x") + kHex[u >> 4U] + kHex[u & 0xFU];
}

[[noreturn]] void fail(std::string_view text, std::size_t pos, std::size_t base,
                       const std::string& expected) {
  throw CandumpParseError(base + pos + 1, expected + ", found " + describe(text, pos));
}

void append_hex(std::string& out, std::uint32_t value, int digits) {
  for (int i = digits - 1; i >= 0; --i) {
    out.push_back(kHex[(value >> (4U * static_cast<unsigned>(i))) & 0xFU]);
  }
}

} // namespace

CandumpParseError::CandumpParseError(std::size_t column, std::string expected)
    : std::runtime_error("column " + std::to_string(column) + ": expected " + expected)
    , column_(column)
    , expected_(std::move(expected)) {}

TimeNs parse_log_timestamp(std::string_view text, std::size_t& pos) {
  std::size_t i = pos;
  if (i >= text.size() || text[i] != '(') {
    fail(text, i, 0, "'(' starting the timestamp");
  }
  ++i;
  const std::size_t digits_start = i;
  std::int64_t secs = 0;
  constexpr std::int64_t kMaxSecs = std::numeric_limits<std::int64_t>::max() / 1'000'000'000 - 1;
  while (i < text.size() && is_digit(text[i])) {
    secs = secs * 10 + (text[i] - '0');
    if (secs > kMaxSecs) {
      fail(text, digits_start, 0, "a timestamp of at most " + std::to_string(kMaxSecs) + " s");
    }
    ++i;
  }
  if (i == digits_start) {
    fail(text, i, 0, "digits of seconds");
  }
  if (i >= text.size() || text[i] != '.') {
    fail(text, i, 0, "'.' between seconds and microseconds");
  }
  ++i;
  std::int64_t micros = 0;
  for (int k = 0; k < 6; ++k, ++i) {
    if (i >= text.size() || !is_digit(text[i])) {
      fail(text, i, 0, "six digits of microseconds");
    }
    micros = micros * 10 + (text[i] - '0');
  }
  if (i >= text.size() || text[i] != ')') {
    fail(text, i, 0, "')' after six digits of microseconds");
  }
  pos = i + 1;
  return secs * 1'000'000'000 + micros * 1'000;
}

void append_log_timestamp(std::string& out, TimeNs t) {
  if (t < 0) {
    throw std::invalid_argument("append_log_timestamp: negative time " + std::to_string(t));
  }
  const TimeNs secs = t / 1'000'000'000;
  const TimeNs micros = (t % 1'000'000'000) / 1'000;
  std::array<char, 32> buf{};
  std::size_t n = 0;
  TimeNs s = secs;
  do {
    buf[n++] = static_cast<char>('0' + s % 10);
    s /= 10;
  } while (s > 0);
  while (n < 10) { // candump: %010lu
    buf[n++] = '0';
  }
  out.push_back('(');
  while (n > 0) {
    out.push_back(buf[--n]);
  }
  out.push_back('.');
  TimeNs div = 100'000;
  for (int k = 0; k < 6; ++k, div /= 10) {
    out.push_back(static_cast<char>('0' + (micros / div) % 10));
  }
  out.push_back(')');
}

CanFrame parse_can_frame(std::string_view text, std::size_t column_base) {
  CanFrame f;
  std::size_t i = 0;
  std::uint32_t id = 0;
  while (i < text.size() && hex_value(text[i]) >= 0) {
    if (i == 8) {
      fail(text, i, column_base, "'#' after at most 8 hex digits of CAN id");
    }
    id = (id << 4U) | static_cast<std::uint32_t>(hex_value(text[i]));
    ++i;
  }
  if (i >= text.size() || text[i] != '#') {
    fail(text, i, column_base, i == 0 ? "hex digits of a CAN id" : "hex digit or '#' after CAN id");
  }
  if (i == 3) {
    if (id > kSffMask) {
      fail(text, 0, column_base, "a standard id of at most 7FF");
    }
  } else if (i == 8) {
    if ((id & ~(kEffMask | kErrFlag)) != 0) {
      fail(text, 0, column_base, "an extended id of at most 1FFFFFFF (or 2xxxxxxx for errors)");
    }
    f.error = (id & kErrFlag) != 0;
    f.extended = !f.error;
    id &= kEffMask;
  } else {
    fail(text, i, column_base, "3 (standard) or 8 (extended) hex digits of CAN id before '#'");
  }
  f.id = id;
  ++i; // '#'
  if (i < text.size() && text[i] == '#') {
    fail(text, i, column_base, "data or 'R' (CAN FD frames '##' are not supported)");
  }
  if (i < text.size() && (text[i] == 'R' || text[i] == 'r')) {
    if (f.error) {
      fail(text, i, column_base, "data (error frames are never RTR)");
    }
    f.rtr = true;
    ++i;
    if (i < text.size()) {
      if (!is_digit(text[i]) || text[i] > '8') {
        fail(text, i, column_base, "end of line or a length 0..8 after 'R'");
      }
      f.dlc = static_cast<std::uint8_t>(text[i] - '0');
      ++i;
    }
    if (i < text.size()) {
      fail(text, i, column_base, "end of line after the RTR length");
    }
    return f;
  }
  std::uint8_t n = 0;
  while (i < text.size()) {
    if (text[i] == '.' && n > 0) { // can-utils accepts '.' between data bytes
      ++i;
      continue;
    }
    const int hi = hex_value(text[i]);
    if (hi < 0) {
      fail(text, i, column_base, "hex digit of a data byte");
    }
    if (n == 8) {
      fail(text, i, column_base, "end of line after 8 data bytes");
    }
    if (i + 1 >= text.size() || hex_value(text[i + 1]) < 0) {
      fail(text, i + 1, column_base, "second hex digit of a data byte");
    }
    f.data[n++] = static_cast<std::uint8_t>((hi << 4) | hex_value(text[i + 1]));
    i += 2;
  }
  f.dlc = n;
  return f;
}

void append_can_frame(std::string& out, const CanFrame& frame) {
  if (frame.error) {
    append_hex(out, (frame.id & kEffMask) | kErrFlag, 8);
  } else if (frame.extended) {
    append_hex(out, frame.id & kEffMask, 8);
  } else {
    append_hex(out, frame.id & kSffMask, 3);
  }
  out.push_back('#');
  const std::uint8_t dlc = frame.dlc > 8 ? std::uint8_t{8} : frame.dlc;
  if (frame.rtr && !frame.error) {
    out.push_back('R');
    if (dlc > 0) { // can-utils prints a non-zero RTR length
      out.push_back(static_cast<char>('0' + dlc));
    }
    return;
  }
  for (std::size_t k = 0; k < dlc; ++k) {
    append_hex(out, frame.data[k], 2);
  }
}

CandumpRecord parse_candump_line(std::string_view line) {
  CandumpRecord r;
  std::size_t pos = 0;
  r.t = parse_log_timestamp(line, pos);
  if (pos >= line.size() || line[pos] != ' ') {
    fail(line, pos, 0, "' ' after the timestamp");
  }
  while (pos < line.size() && line[pos] == ' ') { // candump pads names to equal width
    ++pos;
  }
  const std::size_t iface_start = pos;
  while (pos < line.size() && line[pos] != ' ') {
    const char c = line[pos];
    if (c < 0x21 || c > 0x7E) {
      fail(line, pos, 0, "interface name (printable ASCII)");
    }
    ++pos;
  }
  if (pos == iface_start) {
    fail(line, pos, 0, "an interface name");
  }
  r.iface.assign(line.substr(iface_start, pos - iface_start));
  if (pos >= line.size()) {
    fail(line, pos, 0, "' ' and a CAN frame after the interface name");
  }
  ++pos;
  r.frame = parse_can_frame(line.substr(pos), pos);
  return r;
}

void append_candump_line(std::string& out, TimeNs t, std::string_view iface,
                         const CanFrame& frame) {
  append_log_timestamp(out, t);
  out.push_back(' ');
  out.append(iface);
  out.push_back(' ');
  append_can_frame(out, frame);
}

std::string format_candump_line(TimeNs t, std::string_view iface, const CanFrame& frame) {
  std::string out;
  out.reserve(64);
  append_candump_line(out, t, iface, frame);
  return out;
}

} // namespace fastrack::protocol
