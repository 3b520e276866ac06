// `fastrack toolsim` as a child process: its endpoint, its status over the control lines,
// its JSON-lines log.
#pragma once

#include "child_process.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace fastrack::testing {

inline std::string fastrack_binary() {
  return std::string(FASTRACK_BINARY_DIR) + "/tools/fastrack";
}

/// The value of "key" in a flat JSON object line (numbers, true/false, strings unquoted).
inline std::string json_field(const std::string& line, const std::string& key) {
  const std::regex re("\"" + key + "\":\"?([^,\"}]*)");
  std::smatch m;
  return std::regex_search(line, m, re) ? m[1].str() : std::string();
}

class ToolsimProcess {
public:
  ToolsimProcess(const TempDir& dir, const std::string& listen, std::vector<std::string> extra = {})
      : log_(dir.path() / "toolsim.jsonl")
      , process_(argv(listen, extra), dir.path() / "toolsim.err") {
    const auto line = process_.read_line(std::chrono::seconds(20));
    if (!line || line->rfind("toolsim: listening ", 0) != 0) {
      ADD_FAILURE() << "toolsim did not start: " << line.value_or("(nothing)");
      return;
    }
    endpoint_ = line->substr(std::string("toolsim: listening ").size());
  }

  const std::string& endpoint() const { return endpoint_; }
  ChildProcess& process() { return process_; }

  /// One control line and its one-line reply.
  std::string control(const std::string& line) {
    process_.write_line(line);
    return process_.read_line(std::chrono::seconds(10)).value_or("");
  }
  std::string status(const std::string& key) { return json_field(control("status"), key); }

  std::vector<std::string> log_lines(const std::string& event) const {
    std::ifstream in(log_);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) {
      if (json_field(line, "event") == event) {
        lines.push_back(line);
      }
    }
    return lines;
  }

private:
  std::vector<std::string> argv(const std::string& listen, const std::vector<std::string>& extra) {
    std::vector<std::string> a{fastrack_binary(), "toolsim",    "--listen", listen,
                               "--log",           log_.string()};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }

  std::filesystem::path log_;
  ChildProcess process_;
  std::string endpoint_;
};

} // namespace fastrack::testing
