#include <fastrack/session/session_error.hpp>

namespace fastrack::session {

namespace {

std::string place(const std::filesystem::path& file, std::size_t line, std::size_t column) {
  std::string s = file.string();
  if (line > 0) {
    s += ":" + std::to_string(line);
  }
  if (column > 0) {
    s += ", column " + std::to_string(column);
  }
  return s;
}

} // namespace

SessionError::SessionError(const std::filesystem::path& file, std::size_t line,
                           const std::string& message, std::size_t column)
    : std::runtime_error(place(file, line, column) + ": " + message)
    , file_(file)
    , line_(line)
    , column_(column) {}

} // namespace fastrack::session
