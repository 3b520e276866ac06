#include "json_lines.hpp"

#include <fstream>
#include <stdexcept>

namespace fastrack::e2e {

const std::string& JsonLine::at(const std::string& key) const {
  const auto it = fields.find(key);
  if (it == fields.end()) {
    throw std::runtime_error("no \"" + key + "\" in " + text);
  }
  return it->second;
}

double JsonLine::number(const std::string& key) const {
  return std::stod(at(key));
}

int JsonLine::integer(const std::string& key) const {
  return std::stoi(at(key));
}

bool JsonLine::flag(const std::string& key) const {
  const std::string& v = at(key);
  if (v != "true" && v != "false") {
    throw std::runtime_error("\"" + key + "\" is not a boolean in " + text);
  }
  return v == "true";
}

JsonLine parse_json_line(const std::string& text) {
  JsonLine line;
  line.text = text;
  std::size_t i = 0;
  const auto fail = [&](const char* what) {
    throw std::runtime_error(std::string(what) + " at offset " + std::to_string(i) + " in " + text);
  };
  const auto skip_space = [&] {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) {
      ++i;
    }
  };
  const auto string_at = [&] {
    if (i >= text.size() || text[i] != '"') {
      fail("expected a string");
    }
    const std::size_t end = text.find('"', i + 1);
    if (end == std::string::npos) {
      fail("unterminated string");
    }
    std::string s = text.substr(i + 1, end - i - 1);
    i = end + 1;
    return s;
  };
  skip_space();
  if (i >= text.size() || text[i] != '{') {
    fail("expected '{'");
  }
  ++i;
  for (;;) {
    skip_space();
    if (i < text.size() && text[i] == '}') {
      break;
    }
    const std::string key = string_at();
    skip_space();
    if (i >= text.size() || text[i] != ':') {
      fail("expected ':'");
    }
    ++i;
    skip_space();
    std::string value;
    if (i < text.size() && text[i] == '"') {
      value = string_at();
    } else {
      const std::size_t end = text.find_first_of(",}", i);
      if (end == std::string::npos) {
        fail("unterminated value");
      }
      value = text.substr(i, end - i);
      i = end;
    }
    line.fields[key] = value;
    skip_space();
    if (i < text.size() && text[i] == ',') {
      ++i;
      continue;
    }
    if (i < text.size() && text[i] == '}') {
      break;
    }
    fail("expected ',' or '}'");
  }
  return line;
}

std::vector<JsonLine> read_events(const std::filesystem::path& file, const std::string& event) {
  std::vector<JsonLine> out;
  std::ifstream in(file);
  for (std::string text; std::getline(in, text);) {
    if (text.empty() || text[0] != '{') {
      continue; // the replay's stdout has its summary line too
    }
    JsonLine line = parse_json_line(text);
    if (event.empty() || (line.has("event") && line.at("event") == event)) {
      out.push_back(std::move(line));
    }
  }
  return out;
}

} // namespace fastrack::e2e
