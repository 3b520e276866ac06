// Shared by the device tests (gx2, balancer, replay), over tests/support: a per-test
// temporary folder, `fastrack` child processes with stdout and stderr to files that are
// always stopped, and running an io_context until something has happened (with a hang
// guard, not a pass/fail limit).
#pragma once

#include <fastrack/core/samples.hpp>
#include <fastrack/testsupport/child_process.hpp>
#include <fastrack/testsupport/temp_dir.hpp>

#include <boost/asio/io_context.hpp>
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fastrack::testkit {

inline TimeNs steady_now() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class TempDir : public testsupport::TempDir {
public:
  TempDir()
      : testsupport::TempDir("fastrack-dev") {}
};

using testsupport::fastrack_binary;

/// `fastrack ARGS...` with stdout and stderr to files; stopped and reaped on destruction.
class ChildProcess : public testsupport::ChildProcess {
public:
  ChildProcess(const std::vector<std::string>& args, const std::filesystem::path& out,
               const std::filesystem::path& err)
      : testsupport::ChildProcess(with_binary(args), stdio(out, err)) {}

  /// Blocks until the exit; its exit code.
  int wait() {
    while (!poll()) {
      testsupport::sleep_ms(5);
    }
    return exit_code();
  }

private:
  static std::vector<std::string> with_binary(const std::vector<std::string>& args) {
    std::vector<std::string> argv{fastrack_binary().string()};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  }
  static testsupport::ChildStdio stdio(const std::filesystem::path& out,
                                       const std::filesystem::path& err) {
    testsupport::ChildStdio s;
    s.stdout_file = out;
    s.stderr_file = err;
    return s;
  }
};

/// Runs `io` until `done()` or the hang guard expires; returns done(). The guard only
/// keeps a broken build from hanging the suite: tests assert on what happened.
inline bool run_until(boost::asio::io_context& io, const std::function<bool()>& done,
                      std::chrono::seconds guard = std::chrono::seconds(30)) {
  const auto deadline = std::chrono::steady_clock::now() + guard;
  while (!done() && std::chrono::steady_clock::now() < deadline) {
    io.restart();
    io.run_for(std::chrono::milliseconds(5));
  }
  return done();
}

/// Waits (sleeping) for a file to appear; same hang-guard idea.
inline bool wait_for_path(const std::filesystem::path& p,
                          std::chrono::seconds guard = std::chrono::seconds(30)) {
  return testsupport::wait_for_path(p, guard);
}

} // namespace fastrack::testkit
