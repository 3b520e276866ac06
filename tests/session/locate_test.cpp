// SessionFiles locate(dir): required and optional files.
#include "temp_dir.hpp"

#include <fastrack/session/session_error.hpp>
#include <fastrack/session/session_reader.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

using fastrack::session::locate;
using fastrack::session::SessionError;
using fastrack::test::TempDir;
using ::testing::HasSubstr;

namespace {

std::string error_of(const std::filesystem::path& dir) {
  try {
    locate(dir);
  } catch (const SessionError& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(SessionLocate, NamesTheFirstMissingFile) {
  TempDir dir;
  EXPECT_THAT(error_of(dir.path() / "nope"), HasSubstr("no such directory"));
  EXPECT_THAT(error_of(dir.path()), HasSubstr((dir.path() / "station.toml").string() +
                                              ": missing: a session folder needs station.toml"));
  dir.write("station.toml", "");
  EXPECT_THAT(error_of(dir.path()), HasSubstr("needs imu.log"));
  dir.write("imu.log", "");
  EXPECT_THAT(error_of(dir.path()), HasSubstr("needs can.log"));
  dir.write("can.log", "");
  const auto f = locate(dir.path());
  EXPECT_EQ(f.imu_log, dir.path() / "imu.log");
  EXPECT_FALSE(f.truth_csv);
  EXPECT_FALSE(f.scenario);
  dir.write("truth.csv", "");
  dir.write("scenario.toml", "");
  const auto g = locate(dir.path());
  EXPECT_EQ(g.truth_csv, dir.path() / "truth.csv");
  EXPECT_EQ(g.scenario, dir.path() / "scenario.toml");
}

TEST(SessionLocate, FindsTheBroadSessions) {
  const auto f = locate(std::filesystem::path(FASTRACK_SHARED_DIR) / "data" / "broad" /
                        "01_undisturbed_slow_rotation_A");
  EXPECT_TRUE(f.truth_csv);
  EXPECT_FALSE(f.scenario);
}
