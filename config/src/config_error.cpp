#include <fastrack/config/station.hpp>

namespace fastrack::config {

namespace {
std::string place(const std::string& file, int line, const std::string& key) {
  std::string out = file;
  if (line > 0) {
    out += ":" + std::to_string(line);
  }
  if (!key.empty()) {
    out += ": " + key;
  }
  return out;
}
} // namespace

ConfigError::ConfigError(std::string file, int line, std::string key, const std::string& message)
    : std::runtime_error(place(file, line, key) + ": " + message)
    , file_(std::move(file))
    , line_(line)
    , key_(std::move(key)) {}

} // namespace fastrack::config
