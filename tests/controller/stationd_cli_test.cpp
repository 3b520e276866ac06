// stationd's command line: --time-scale is for replays only.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace {

struct Outcome {
  int status = -1;
  std::string output;
};

Outcome run(const std::string& args) {
  const std::string command = std::string(FASTRACK_BINARY_DIR) + "/controller/stationd " + args +
                              " --station " + FASTRACK_SOURCE_DIR +
                              "/config/stations/thesis_testbed.toml 2>&1";
  Outcome r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    return r;
  }
  std::array<char, 512> buffer{};
  while (std::fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr) {
    r.output += buffer.data();
  }
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(ControllerStationdCli, TimeScaleNeedsTheReplaysSync) {
  // stationd's own SYNC producer runs on the steady clock: a scaled clock needs --no-sync.
  const Outcome r = run("--time-scale 20");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--time-scale 20 is for replayed sessions: give --no-sync"),
            std::string::npos)
      << r.output;
}

TEST(ControllerStationdCli, TimeScaleMustBePositive) {
  const Outcome r = run("--no-sync --time-scale 0");
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("--time-scale"), std::string::npos) << r.output;
}

} // namespace
