// can.log: candump -l lines through protocol/candump, with file and line in errors.
#include <fastrack/session/can_log.hpp>
#include <fastrack/session/session_error.hpp>

namespace fastrack::session {

CanLogReader::CanLogReader(const std::filesystem::path& path)
    : path_(path)
    , in_(path) {
  if (!in_) {
    throw SessionError(path_, 0, "cannot open for reading");
  }
}

bool CanLogReader::next(CanLogRecord& record) {
  while (std::getline(in_, text_)) {
    ++line_;
    if (text_.empty()) {
      continue;
    }
    try {
      record = protocol::parse_candump_line(text_);
    } catch (const protocol::CandumpParseError& e) {
      throw SessionError(path_, line_, "expected " + e.expected(), e.column());
    }
    return true;
  }
  if (in_.bad()) {
    throw SessionError(path_, line_ + 1, "read error");
  }
  return false;
}

CanLogWriter::CanLogWriter(const std::filesystem::path& path)
    : path_(path)
    , out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_) {
    throw SessionError(path_, 0, "cannot open for writing");
  }
}

void CanLogWriter::write(TimeNs t, std::string_view iface, const protocol::CanFrame& frame) {
  if (t < 0) {
    throw SessionError(path_, 0, "negative time " + std::to_string(t));
  }
  bool printable = !iface.empty();
  for (const char c : iface) {
    printable = printable && c >= 0x21 && c <= 0x7E;
  }
  if (!printable) {
    throw SessionError(path_, 0,
                       "interface name '" + std::string(iface) +
                           "' must be non-empty printable ASCII without spaces");
  }
  line_.clear();
  protocol::append_candump_line(line_, t, iface, frame);
  line_.push_back('\n');
  out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
  if (!out_) {
    throw SessionError(path_, 0, "write failed");
  }
}

void CanLogWriter::flush() {
  out_.flush();
  if (!out_) {
    throw SessionError(path_, 0, "flush failed");
  }
}

} // namespace fastrack::session
