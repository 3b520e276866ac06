// A child process of a test: spawned with an argv (no shell), stdout and stderr to files
// or pipes, always stopped and reaped — the destructor sends SIGTERM, waits a grace
// period, then SIGKILL — so a failing test leaves no process behind.
#pragma once

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <sys/types.h>
#include <vector>

namespace fastrack::testsupport {

struct ChildStdio {
  bool stdin_pipe = false;           ///< write_line() to the child's stdin
  bool stdout_pipe = false;          ///< read_line() from its stdout (else stdout_file)
  std::filesystem::path stdout_file; ///< truncated; empty: inherited (unless stdout_pipe)
  std::filesystem::path stderr_file; ///< truncated (appended if stderr_append); empty: inherited
  bool stderr_append = false;
};

class ChildProcess {
public:
  /// argv[0] is a path (not searched in PATH); throws std::runtime_error if spawning fails.
  explicit ChildProcess(std::vector<std::string> argv, ChildStdio stdio = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  const std::vector<std::string>& argv() const { return argv_; }

  void write_line(const std::string& line);
  /// The next stdout line (stdout_pipe), or nullopt if none came within `timeout`.
  std::optional<std::string> read_line(std::chrono::milliseconds timeout);

  void signal(int sig);
  void terminate(); ///< SIGTERM
  /// SIGKILL and reap.
  void kill();
  /// True once the process has exited (reaps it; non-blocking).
  bool poll();
  bool running() { return !poll(); }
  /// Waits for the exit; the waitpid status, or nullopt if it still runs after `timeout`.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  /// SIGTERM, up to `grace` for the exit, then SIGKILL; the exit code (see exit_code()).
  int stop(std::chrono::milliseconds grace = std::chrono::seconds(5));
  /// After the exit: the exit code, or 128 + signal number; -1 while running.
  int exit_code() const { return exit_code_; }
  /// The raw waitpid status after the exit.
  int status() const { return status_; }

  std::string stdout_text() const; ///< the stdout file's content so far
  std::string stderr_text() const; ///< the stderr file's content so far

private:
  void reaped(int status);

  std::vector<std::string> argv_;
  ChildStdio stdio_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
  int exit_code_ = -1;
  int stdin_fd_ = -1;
  int stdout_fd_ = -1;
  std::string buffer_;
};

void sleep_ms(int ms);

/// Polls `done` every 10 ms until it is true or `timeout` passes; returns done(). A hang
/// guard for tests, not a measurement.
template <class Predicate>
bool eventually(Predicate done, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (done()) {
      return true;
    }
    sleep_ms(10);
  }
  return done();
}

/// Waits for a path (a file, socket or symlink, dangling or not) to exist.
bool wait_for_path(const std::filesystem::path& path,
                   std::chrono::milliseconds timeout = std::chrono::seconds(30));

/// The whole content of a file ("" if it cannot be read).
std::string read_text(const std::filesystem::path& file);

/// The binaries of this build.
std::filesystem::path fastrack_binary();
std::filesystem::path stationd_binary();

} // namespace fastrack::testsupport
