// update_calibration_text() / update_calibration_section(): `fastrack
// calibrate` writes its results into a station file a person maintains, so
// only the [calibration] table's lines change; comments and layout elsewhere
// stay as they were.
#include "section_reader.hpp"
#include "toml_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace fastrack::config {

namespace {

/// Lines with their terminators, so joining them gives the text back byte for byte.
std::vector<std::string> split_lines(std::string_view text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::size_t stop = end == std::string_view::npos ? text.size() : end + 1;
    lines.emplace_back(text.substr(start, stop - start));
    start = stop;
  }
  return lines;
}

bool is_calibration_header(const std::string& line) {
  std::string compact;
  for (const char c : line) {
    if (c == '#') {
      break;
    }
    if (c != ' ' && c != '\t' && c != '\r' && c != '\n') {
      compact += c;
    }
  }
  return compact == "[calibration]";
}

int to_int(toml::source_index line) {
  return line > 0x7fffffffu ? 0 : static_cast<int>(line);
}

} // namespace

std::string update_calibration_text(std::string_view text, const std::string& name,
                                    const CalibrationConfig& calibration) {
  parse_station(text, name); // only a valid station file is rewritten
  const toml::table document = toml::parse(text, std::string_view(name));
  std::vector<std::string> lines = split_lines(text);
  const std::string newline =
      !lines.empty() && lines[0].size() >= 2 && lines[0][lines[0].size() - 2] == '\r' ? "\r\n"
                                                                                      : "\n";
  const std::string section = detail::calibration_section(calibration, newline);

  // Lines (1-based) that belong to the old table: each key from its own line
  // to the end of its value, plus the header when it is a [calibration] line.
  std::vector<bool> drop(lines.size() + 1, false);
  std::size_t insert_at = lines.size(); // 0-based index to insert before
  bool has_header = false;
  if (const auto* table = document.get_as<toml::table>("calibration")) {
    const int header = to_int(table->source().begin.line);
    if (header >= 1 && static_cast<std::size_t>(header) <= lines.size() &&
        is_calibration_header(lines[static_cast<std::size_t>(header - 1)])) {
      has_header = true;
      drop[static_cast<std::size_t>(header)] = true;
      insert_at = static_cast<std::size_t>(header - 1);
    }
    if (table->is_inline()) {
      // `calibration = { ... }`: a key/value takes its lines to itself.
      for (int line = header; line >= 1 && line <= to_int(table->source().end.line) &&
                              static_cast<std::size_t>(line) <= lines.size();
           ++line) {
        drop[static_cast<std::size_t>(line)] = true;
      }
    }
    int last = header;
    for (auto&& [key, value] : *table) {
      const int from = to_int(key.source().begin.line);
      const int to = std::max(from, to_int(value.source().end.line));
      for (int line = from;
           line >= 1 && line <= to && static_cast<std::size_t>(line) <= lines.size(); ++line) {
        drop[static_cast<std::size_t>(line)] = true;
      }
      last = std::max(last, to);
    }
    // Comments between the header and the table's last key describe the old
    // values; those after it belong to whatever follows.
    if (has_header) {
      for (int line = header; line <= last && static_cast<std::size_t>(line) <= lines.size();
           ++line) {
        drop[static_cast<std::size_t>(line)] = true;
      }
    }
  }

  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i == insert_at) {
      out += section;
    }
    if (!drop[i + 1]) {
      out += lines[i];
    }
  }
  if (insert_at == lines.size()) {
    // A new table at the end (or the old one was given inline / by dotted keys).
    if (!out.empty() && out.back() != '\n') {
      out += newline;
    }
    out += newline + section;
  }

  const Station check = parse_station(out, name);
  if (!(check.calibration == calibration)) {
    throw ConfigError(name, 0, "calibration",
                      "the rewritten file does not read back the calibration that was written");
  }
  return out;
}

void update_calibration_section(const std::filesystem::path& file,
                                const CalibrationConfig& calibration) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw ConfigError(file.string(), 0, "", std::string("cannot open: ") + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  in.close();
  const std::string updated = update_calibration_text(text.str(), file.string(), calibration);

  // Write next to the file and rename over it: a crash leaves the old or the new file.
  std::filesystem::path temporary = file;
  temporary += ".tmp";
  {
    std::ofstream outfile(temporary, std::ios::binary | std::ios::trunc);
    outfile << updated;
    outfile.flush();
    if (!outfile) {
      throw ConfigError(temporary.string(), 0, "",
                        std::string("cannot write: ") + std::strerror(errno));
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, file, error);
  if (error) {
    const std::string reason = error.message();
    std::filesystem::remove(temporary, error);
    throw ConfigError(file.string(), 0, "", "cannot replace: " + reason);
  }
}

} // namespace fastrack::config
