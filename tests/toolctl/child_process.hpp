// What the toolctl tests need around real processes: a temporary folder, a free TCP port,
// a child with pipes on stdin/stdout that is always killed and reaped.
#pragma once

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <sys/types.h>
#include <vector>

namespace fastrack::testing {

/// A fresh folder under the system temp dir, removed with everything in it.
class TempDir {
public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

private:
  std::filesystem::path path_;
};

/// A TCP port on 127.0.0.1 that was free a moment ago (bound to port 0, then released).
int free_tcp_port();

class ChildProcess {
public:
  /// Starts argv[0] (a path) with stdin and stdout on pipes; stderr goes to `stderr_file`
  /// (or is inherited if empty).
  explicit ChildProcess(std::vector<std::string> argv,
                        const std::filesystem::path& stderr_file = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void write_line(const std::string& line);
  /// The next stdout line, or nullopt if none arrived within `timeout` or the pipe closed.
  std::optional<std::string> read_line(std::chrono::milliseconds timeout);
  void signal(int sig);
  /// Waits for the exit; the exit status as from waitpid, or nullopt after `timeout`.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  /// SIGKILL and reap (what the destructor does if it still runs).
  void kill();

private:
  pid_t pid_ = -1;
  int stdin_fd_ = -1;
  int stdout_fd_ = -1;
  std::string buffer_;
};

/// Polls `done` every 10 ms until it returns true or `timeout` passes.
template <class Predicate>
bool eventually(Predicate done, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (done()) {
      return true;
    }
    struct timespec ts {
      0, 10'000'000
    };
    nanosleep(&ts, nullptr);
  }
  return done();
}

} // namespace fastrack::testing
