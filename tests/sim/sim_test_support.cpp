#include "sim_test_support.hpp"

#include <fastrack/protocol/gx2_packet.hpp>
#include <fastrack/session/imu_log.hpp>
#include <fastrack/sim/session_simulator.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fastrack::sim::test {

int run(const std::string& command, std::string* output) {
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) {
    return -1;
  }
  std::string text;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) {
    text.append(buf.data(), n);
  }
  const int status = ::pclose(pipe);
  if (output) {
    *output = text;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::filesystem::path source_dir() {
  return FASTRACK_SOURCE_DIR;
}

bool simulate(const std::filesystem::path& scenario, const std::filesystem::path& out,
              std::uint64_t seed, bool ideal, const std::filesystem::path& station) {
  SimulationOptions options;
  options.scenario = scenario;
  options.out = out;
  options.seed = seed;
  options.ideal = ideal;
  if (!station.empty()) {
    options.station = station;
  }
  try {
    simulate_session(options);
  } catch (const std::exception& e) {
    ADD_FAILURE() << scenario << ": " << e.what();
    return false;
  }
  return true;
}

bool simulate_cli(const std::filesystem::path& scenario, const std::filesystem::path& out,
                  std::uint64_t seed, std::string* output) {
  const std::string cmd = fastrack_binary().string() + " simulate --scenario '" +
                          scenario.string() + "' --out '" + out.string() + "' --seed " +
                          std::to_string(seed);
  const int rc = run(cmd, output);
  EXPECT_EQ(rc, 0) << cmd << "\n" << (output ? *output : "");
  return rc == 0;
}

std::string read_file(const std::filesystem::path& file) {
  return testsupport::read_text(file);
}

LoadedSession load_session(const std::filesystem::path& dir) {
  LoadedSession out;
  session::ImuLogReader reader(dir / "imu.log");
  session::ImuLogChunk chunk;
  while (reader.next(chunk)) {
    const auto sample = gx2::decode_sample(chunk.bytes);
    if (!sample) {
      ++out.checksum_errors;
      continue;
    }
    SessionSample s;
    s.arrival_ns = chunk.t;
    s.timer = sample->timer;
    for (int i = 0; i < 3; ++i) {
      const auto u = static_cast<std::size_t>(i);
      s.accel[i] = static_cast<double>(sample->accel_g[u]) * gx2::kMetresPerSecond2PerG;
      s.gyro[i] = static_cast<double>(sample->rate_rads[u]);
      s.mag[i] = static_cast<double>(sample->mag_gauss[u]);
    }
    out.imu.push_back(s);
  }
  session::TruthReader truth(dir / "truth.csv");
  session::TruthRow row;
  while (truth.next(row)) {
    out.truth.push_back(row);
  }
  return out;
}

} // namespace fastrack::sim::test
