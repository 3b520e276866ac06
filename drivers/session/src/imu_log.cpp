// imu.log lines: "(SECONDS.MICROS) rx|tx HEX" (wire.md §4).
#include <fastrack/protocol/candump.hpp>
#include <fastrack/session/imu_log.hpp>
#include <fastrack/session/session_error.hpp>

namespace fastrack::session {

namespace {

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

} // namespace

void parse_imu_log_line(std::string_view text, ImuLogChunk& chunk,
                        const std::filesystem::path& file, std::size_t line) {
  std::size_t pos = 0;
  try {
    chunk.t = protocol::parse_log_timestamp(text, pos);
  } catch (const protocol::CandumpParseError& e) {
    throw SessionError(file, line, "expected " + e.expected(), e.column());
  }
  if (pos >= text.size() || text[pos] != ' ') {
    throw SessionError(file, line, "expected ' ' after the timestamp", pos + 1);
  }
  ++pos;
  const std::string_view dir = text.substr(pos, 2);
  if (dir == "rx") {
    chunk.tx = false;
  } else if (dir == "tx") {
    chunk.tx = true;
  } else {
    throw SessionError(file, line, "expected direction 'rx' or 'tx'", pos + 1);
  }
  pos += 2;
  if (pos >= text.size() || text[pos] != ' ') {
    throw SessionError(file, line, "expected ' ' and hex bytes after the direction", pos + 1);
  }
  ++pos;
  if (pos >= text.size()) {
    throw SessionError(file, line, "expected hex bytes", pos + 1);
  }
  chunk.bytes.clear();
  while (pos < text.size()) {
    const int hi = hex_value(text[pos]);
    if (hi < 0) {
      throw SessionError(file, line, "expected a hex digit", pos + 1);
    }
    if (pos + 1 >= text.size()) {
      throw SessionError(file, line, "odd number of hex digits (truncated byte)", pos + 1);
    }
    const int lo = hex_value(text[pos + 1]);
    if (lo < 0) {
      throw SessionError(file, line, "expected a hex digit", pos + 2);
    }
    chunk.bytes.push_back(static_cast<std::uint8_t>((hi << 4) | lo));
    pos += 2;
  }
}

void append_imu_log_line(std::string& out, TimeNs t, bool tx, std::span<const std::uint8_t> bytes) {
  protocol::append_log_timestamp(out, t);
  out.append(tx ? " tx " : " rx ");
  for (const std::uint8_t b : bytes) {
    out.push_back(kHex[b >> 4U]);
    out.push_back(kHex[b & 0xFU]);
  }
}

ImuLogReader::ImuLogReader(const std::filesystem::path& path)
    : path_(path)
    , in_(path) {
  if (!in_) {
    throw SessionError(path_, 0, "cannot open for reading");
  }
}

bool ImuLogReader::next(ImuLogChunk& chunk) {
  while (std::getline(in_, text_)) {
    ++line_;
    if (text_.empty()) {
      continue;
    }
    parse_imu_log_line(text_, chunk, path_, line_);
    return true;
  }
  if (in_.bad()) {
    throw SessionError(path_, line_ + 1, "read error");
  }
  return false;
}

ImuLogWriter::ImuLogWriter(const std::filesystem::path& path)
    : path_(path)
    , out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_) {
    throw SessionError(path_, 0, "cannot open for writing");
  }
}

void ImuLogWriter::write(TimeNs t, bool tx, std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) {
    return;
  }
  if (t < 0) {
    throw SessionError(path_, 0, "negative time " + std::to_string(t));
  }
  line_.clear();
  append_imu_log_line(line_, t, tx, bytes);
  line_.push_back('\n');
  out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
  if (!out_) {
    throw SessionError(path_, 0, "write failed");
  }
}

void ImuLogWriter::flush() {
  out_.flush();
  if (!out_) {
    throw SessionError(path_, 0, "flush failed");
  }
}

} // namespace fastrack::session
