// The toolctl tests' view of tests/support: their children (fastrack toolsim, socat, the
// pymodbus peer) take control lines on stdin and answer on stdout.
#pragma once

#include <fastrack/testsupport/child_process.hpp>
#include <fastrack/testsupport/free_port.hpp>
#include <fastrack/testsupport/temp_dir.hpp>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace fastrack::testing {

using testsupport::eventually;
using testsupport::free_tcp_port;

class TempDir : public testsupport::TempDir {
public:
  TempDir()
      : testsupport::TempDir("fastrack-toolctl") {}
};

/// A child with stdin and stdout on pipes; stderr appended to `stderr_file` (or inherited).
class ChildProcess : public testsupport::ChildProcess {
public:
  explicit ChildProcess(std::vector<std::string> argv,
                        const std::filesystem::path& stderr_file = {})
      : testsupport::ChildProcess(std::move(argv), stdio(stderr_file)) {}

private:
  static testsupport::ChildStdio stdio(const std::filesystem::path& stderr_file) {
    testsupport::ChildStdio s;
    s.stdin_pipe = true;
    s.stdout_pipe = true;
    s.stderr_file = stderr_file;
    s.stderr_append = true;
    return s;
  }
};

} // namespace fastrack::testing
