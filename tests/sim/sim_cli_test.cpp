// The `fastrack simulate` command: the same session as the library, a summary on
// stdout, and scenario errors reported with file, line and key and a failing exit.
#include "sim_test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace fastrack::sim::test {
namespace {

TEST(SimulateCommand, WritesTheSessionTheLibraryWrites) {
  TempDir dir;
  const auto sc = source_dir() / "tools/scenarios/twelve_bolt_unknown_orientation.toml";
  std::string output;
  ASSERT_TRUE(simulate_cli(sc, dir.path() / "cli", 21, &output));
  ASSERT_TRUE(simulate(sc, dir.path() / "lib", 21, false));
  for (const char* f : {"station.toml", "scenario.toml", "imu.log", "can.log", "truth.csv"}) {
    EXPECT_TRUE(read_file(dir.path() / "cli" / f) == read_file(dir.path() / "lib" / f)) << f;
  }
  EXPECT_NE(output.find("fastened: B1 B10 B11 B4 B12 B5 B6 B7"), std::string::npos) << output;
  EXPECT_NE(output.find("open: -"), std::string::npos) << output;
  // scenario.toml is the scenario, with the seed noted at the top.
  const std::string copy = read_file(dir.path() / "cli/scenario.toml");
  EXPECT_NE(copy.find("--seed 21"), std::string::npos);
  EXPECT_NE(copy.find(read_file(sc)), std::string::npos);
}

TEST(SimulateCommand, ScenarioErrorsNameFileLineAndKey) {
  TempDir dir;
  const auto sc = dir.path() / "bad.toml";
  std::ofstream(sc) << "station = \""
                    << (source_dir() / "config/stations/thesis_testbed.toml").string()
                    << "\"\n[[step]]\naction = \"fasten\"\nbolt = \"B1\"\n[[step]]\naction = "
                       "\"fasten\"\nbolt = \"B5\"\n";
  std::string output;
  const int rc = run(fastrack_binary().string() + " simulate --scenario '" + sc.string() +
                         "' --out '" + (dir.path() / "out").string() + "'",
                     &output);
  EXPECT_NE(rc, 0);
  EXPECT_NE(output.find(sc.string() + ":5: step[1].bolt: B5 is not due (B4 is due)"),
            std::string::npos)
      << output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "imu.log"));
}

} // namespace
} // namespace fastrack::sim::test
