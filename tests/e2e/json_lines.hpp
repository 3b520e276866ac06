// The JSON lines of the virtual tool controller's log (flat objects: numbers, booleans,
// strings without escapes), read into field maps.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fastrack::e2e {

struct JsonLine {
  std::map<std::string, std::string> fields; ///< strings unquoted
  std::string text;

  const std::string& at(const std::string& key) const;
  bool has(const std::string& key) const { return fields.count(key) != 0; }
  double number(const std::string& key) const;
  int integer(const std::string& key) const;
  bool flag(const std::string& key) const; ///< "true" / "false"
};

/// Every line of `file` whose "event" is `event` (all lines if `event` is empty).
std::vector<JsonLine> read_events(const std::filesystem::path& file, const std::string& event = {});

/// One flat object; throws std::runtime_error naming the line and offset if malformed.
JsonLine parse_json_line(const std::string& text);

} // namespace fastrack::e2e
