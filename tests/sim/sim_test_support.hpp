// Shared by the simulator's session tests: run `fastrack simulate`, read a session
// folder back into memory (sessions here are a few minutes at most).
#pragma once

#include <fastrack/session/truth_csv.hpp>
#include <fastrack/testsupport/child_process.hpp>
#include <fastrack/testsupport/temp_dir.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fastrack::sim::test {

/// A fresh folder under the system temp dir, removed by the destructor (tests/support).
class TempDir : public testsupport::TempDir {
public:
  TempDir()
      : testsupport::TempDir("fastrack-sim") {}
};

/// Runs a command line; returns the exit status, stdout+stderr in `output`.
int run(const std::string& command, std::string* output = nullptr);

using testsupport::fastrack_binary;
std::filesystem::path source_dir();
/// simulate_session() in this process; fails the test (returns false) on an error.
bool simulate(const std::filesystem::path& scenario, const std::filesystem::path& out,
              std::uint64_t seed, bool ideal, const std::filesystem::path& station = {});
/// The `fastrack simulate` command; fails the test (returns false) on a non-zero exit.
bool simulate_cli(const std::filesystem::path& scenario, const std::filesystem::path& out,
                  std::uint64_t seed, std::string* output);

struct SessionSample {
  std::int64_t arrival_ns = 0;
  std::uint32_t timer = 0;
  Eigen::Vector3d accel{0, 0, 0}; ///< m/s²
  Eigen::Vector3d gyro{0, 0, 0};  ///< rad/s
  Eigen::Vector3d mag{0, 0, 0};
};

struct LoadedSession {
  std::vector<SessionSample> imu;
  std::vector<session::TruthRow> truth;
  std::uint64_t checksum_errors = 0; ///< lines that did not decode as one valid packet
};

LoadedSession load_session(const std::filesystem::path& dir);
std::string read_file(const std::filesystem::path& file);

} // namespace fastrack::sim::test
