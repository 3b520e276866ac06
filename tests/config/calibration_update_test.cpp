// update_calibration_*() rewrites only the [calibration] table: every other
// line of the file, comments included, is kept byte for byte.
#include "station_test_util.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace fastrack::config::test {
namespace {

CalibrationConfig fitted() {
  CalibrationConfig c;
  c.accel_gain = {1.0123, 0.9876, 1.0005};
  c.accel_bias = {0.051, -0.032, 0.117};
  c.accel_misalignment = {1, 0.011, -0.002, -0.004, 1, 0.006, 0.001, -0.003, 1};
  c.gyro_gain = {1.002, 0.998, 1.001};
  c.gyro_bias = {0.0012, -0.0007, 0.0003};
  return c;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
  }
  return lines;
}

/// The lines of `text` outside its [calibration] table (header to next header).
std::vector<std::string> outside_calibration(const std::string& text) {
  std::vector<std::string> kept;
  bool inside = false;
  for (const std::string& line : lines_of(text)) {
    if (!line.empty() && line[0] == '[') {
      inside = line.rfind("[calibration]", 0) == 0;
    }
    if (!inside) {
      kept.push_back(line);
    }
  }
  return kept;
}

void expect_same_except_calibration(const Station& before, const Station& after) {
  Station a = before;
  Station b = after;
  a.calibration = {};
  b.calibration = {};
  a.source.clear();
  b.source.clear();
  EXPECT_EQ(a, b);
}

TEST(ConfigCalibrationUpdate, ReplacesTheTableAndKeepsEveryOtherLine) {
  const std::string text = read_text(stations_dir() / "thesis_testbed.toml");
  const std::string updated = update_calibration_text(text, "thesis_testbed.toml", fitted());
  const Station before = parse_station(text, "before.toml");
  const Station after = parse_station(updated, "after.toml");
  EXPECT_EQ(after.calibration, fitted());
  expect_same_except_calibration(before, after);
  // The comments of the file survive, including the one just above the table
  // and those in the sections after it.
  EXPECT_EQ(outside_calibration(updated), outside_calibration(text));
  for (const char* comment :
       {"# 3DM-GX2 on the bottom of the tool", "# Tool holder (§4.4.2", "# Bolts of Table 5-3."}) {
    EXPECT_NE(updated.find(comment), std::string::npos) << comment;
  }
  // The old table's own comment described the old values and is gone.
  EXPECT_EQ(updated.find("# Unity gains and zero biases"), std::string::npos);
  // The table stays where it was: between [imu] and [balancer].
  EXPECT_LT(updated.find("[imu]"), updated.find("[calibration]"));
  EXPECT_LT(updated.find("[calibration]"), updated.find("[balancer]"));
  // Doing it again changes nothing.
  EXPECT_EQ(update_calibration_text(updated, "after.toml", fitted()), updated);
}

TEST(ConfigCalibrationUpdate, AppendsATableWhenThereIsNone) {
  const std::string text =
      read_text(broad_dir() / "01_undisturbed_slow_rotation_A" / "station.toml");
  ASSERT_EQ(text.find("[calibration]"), std::string::npos);
  const std::string updated = update_calibration_text(text, "broad.toml", fitted());
  ASSERT_GE(updated.size(), text.size());
  EXPECT_EQ(updated.substr(0, text.size()), text); // the whole old file, untouched, first
  const Station after = parse_station(updated, "after.toml");
  EXPECT_EQ(after.calibration, fitted());
  expect_same_except_calibration(parse_station(text, "before.toml"), after);
}

TEST(ConfigCalibrationUpdate, InlineCalibrationTableIsMovedToItsOwnSection) {
  const std::string text = "# top comment\ncalibration = { gyro_bias = [0.1, 0.2, 0.3] }\n" +
                           kBaseStation.substr(0, kBaseStation.find("[calibration]")) +
                           kBaseStation.substr(kBaseStation.find("[balancer]"));
  ASSERT_EQ(parse_station(text, "inline.toml").calibration.gyro_bias, (Vec3{0.1, 0.2, 0.3}));
  const std::string updated = update_calibration_text(text, "inline.toml", fitted());
  EXPECT_EQ(parse_station(updated, "after.toml").calibration, fitted());
  EXPECT_EQ(updated.find("calibration = {"), std::string::npos);
  EXPECT_EQ(updated.rfind("# top comment\n", 0), 0u);
}

TEST(ConfigCalibrationUpdate, InvalidFileIsRefusedAndLeftAlone) {
  TempDir dir;
  const auto file = dir.path() / "station.toml";
  const std::string bad = replaced(kBaseStation, "baud = 115200", "baud = 3");
  write_text(file, bad);
  try {
    update_calibration_section(file, fitted());
    FAIL() << "accepted an invalid station";
  } catch (const ConfigError& error) {
    EXPECT_EQ(error.key(), "imu.baud");
    EXPECT_EQ(error.file(), file.string());
  }
  EXPECT_EQ(read_text(file), bad);
}

TEST(ConfigCalibrationUpdate, RewritesAFileInPlace) {
  TempDir dir;
  const auto file = dir.path() / "station.toml";
  const std::string text = read_text(stations_dir() / "twelve_bolt.toml");
  write_text(file, text);
  update_calibration_section(file, fitted());
  const std::string updated = read_text(file);
  EXPECT_EQ(outside_calibration(updated), outside_calibration(text));
  EXPECT_EQ(load_station(file).calibration, fitted());
  // nothing left next to it
  int entries = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    ++entries;
  }
  EXPECT_EQ(entries, 1);
}

TEST(ConfigCalibrationUpdate, KeepsWindowsLineEndings) {
  std::string text;
  for (const std::string& line : lines_of(kBaseStation)) {
    text += line + "\r\n";
  }
  const std::string updated = update_calibration_text(text, "crlf.toml", fitted());
  EXPECT_EQ(parse_station(updated, "crlf.toml").calibration, fitted());
  for (std::size_t i = 0; i < updated.size(); ++i) {
    if (updated[i] == '\n') {
      ASSERT_TRUE(i > 0 && updated[i - 1] == '\r') << "bare LF at byte " << i;
    }
  }
}

} // namespace
} // namespace fastrack::config::test
