// The one error type of session files: what() reads "FILE:LINE: message" or
// "FILE:LINE, column N: message", so a person can go straight to the place.
#pragma once

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace fastrack::session {

class SessionError : public std::runtime_error {
public:
  /// line 0 = the file as a whole (e.g. it cannot be opened); column 0 = not applicable.
  SessionError(const std::filesystem::path& file, std::size_t line, const std::string& message,
               std::size_t column = 0);
  const std::filesystem::path& file() const { return file_; }
  std::size_t line() const { return line_; }
  std::size_t column() const { return column_; }

private:
  std::filesystem::path file_;
  std::size_t line_;
  std::size_t column_;
};

} // namespace fastrack::session
