// Scenario files: what loads, and errors that name file, line and key.
#include <fastrack/config/station.hpp>
#include <fastrack/sim/operator_model.hpp>
#include <fastrack/sim/scenario.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace fastrack::sim {
namespace {

const std::filesystem::path kSource = FASTRACK_SOURCE_DIR;
const std::filesystem::path kTestbed = kSource / "config/stations/thesis_testbed.toml";

config::ConfigError error_of(const std::string& text) {
  try {
    parse_scenario(text, "sc.toml", kSource / "tools/scenarios");
  } catch (const config::ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return config::ConfigError("", 0, "", "");
}

config::ConfigError plan_error_of(const std::string& text) {
  const Scenario sc = parse_scenario(text, "sc.toml", kSource / "tools/scenarios");
  const config::Station station = config::load_station(kTestbed);
  try {
    plan_session(station, sc, 1);
  } catch (const config::ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return config::ConfigError("", 0, "", "");
}

TEST(Scenario, BundledFilesLoadAndNameTheirStations) {
  for (const char* name : {"thesis_testbed.toml", "twelve_bolt_unknown_orientation.toml",
                           "operator_errors.toml", "twelve_bolt_operator_errors.toml"}) {
    const Scenario sc = load_scenario(kSource / "tools/scenarios" / name);
    EXPECT_TRUE(std::filesystem::exists(sc.station)) << name << ": " << sc.station;
    EXPECT_EQ(sc.steps.empty(), sc.operator_errors.has_value()) << name;
  }
  EXPECT_EQ(
      load_scenario(kSource / "tools/scenarios/twelve_bolt_unknown_orientation.toml").tracker_init,
      "unknown");
  const Scenario thesis = load_scenario(kSource / "tools/scenarios/thesis_testbed.toml");
  EXPECT_DOUBLE_EQ(thesis.encoder.slow_error_m, 0.007);
}

TEST(Scenario, StepsAndSettingsAreRead) {
  const Scenario sc = parse_scenario(R"(station = "x.toml"
[imu_errors]
gyro_bias_dps = 0.5
[timing]
timer_wrap_s = 12
[[step]]
action = "fasten"
bolt = "B1"
result = "nok"
duration = 2.5
[[step]]
action = "spin"
turns = 2
)",
                                     "sc.toml", "/some/where");
  EXPECT_EQ(sc.station, std::filesystem::path("/some/where/x.toml"));
  EXPECT_DOUBLE_EQ(sc.imu.gyro_bias_dps, 0.5);
  EXPECT_DOUBLE_EQ(sc.timing.timer_wrap_s, 12.0);
  ASSERT_EQ(sc.steps.size(), 2U);
  EXPECT_EQ(sc.steps[0].action, StepAction::Fasten);
  EXPECT_FALSE(sc.steps[0].result_ok);
  EXPECT_DOUBLE_EQ(*sc.steps[0].duration, 2.5);
  EXPECT_EQ(sc.steps[0].line, 6);
  EXPECT_DOUBLE_EQ(sc.steps[1].turns, 2.0);
}

TEST(Scenario, UnknownKeyNamesLineAndKey) {
  const auto e = error_of("[[step]]\naction = \"idle\"\n\n[imu_errors]\ngyro_bias = 0.1\n");
  EXPECT_EQ(e.file(), "sc.toml");
  EXPECT_EQ(e.line(), 5);
  EXPECT_EQ(e.key(), "imu_errors.gyro_bias");
  const auto top = error_of("stations = \"a.toml\"\n[[step]]\naction = \"idle\"\n");
  EXPECT_EQ(top.line(), 1);
  EXPECT_EQ(top.key(), "stations");
}

TEST(Scenario, BadValuesNameLineAndKey) {
  const auto action = error_of("[[step]]\naction = \"idle\"\n[[step]]\naction = \"dance\"\n");
  EXPECT_EQ(action.line(), 4);
  EXPECT_EQ(action.key(), "step[1].action");
  EXPECT_NE(std::string(action.what()).find("dance"), std::string::npos);

  const auto no_bolt = error_of("[[step]]\naction = \"fasten\"\n");
  EXPECT_EQ(no_bolt.key(), "step[0].bolt");
  EXPECT_EQ(no_bolt.line(), 1);

  const auto result = error_of("[[step]]\naction = \"fasten\"\nbolt = \"B1\"\nresult = \"bad\"\n");
  EXPECT_EQ(result.line(), 4);
  EXPECT_EQ(result.key(), "step[0].result");

  const auto negative = error_of("[timing]\nimu_jitter_ms = -1\n[[step]]\naction = \"idle\"\n");
  EXPECT_EQ(negative.line(), 2);
  EXPECT_EQ(negative.key(), "timing.imu_jitter_ms");

  const auto type = error_of("[operator]\nrundown_s = 2\n[[step]]\naction = \"idle\"\n");
  EXPECT_EQ(type.key(), "operator.rundown_s");

  const auto syntax = error_of("[[step]]\naction = \n");
  EXPECT_EQ(syntax.line(), 2);

  EXPECT_EQ(error_of("name = \"no steps\"\n").key(), "step");
}

TEST(Scenario, StepsAreCheckedAgainstTheStation) {
  // B4 is second in the testbed's sequence: fastening it first would be blocked.
  const auto not_due = plan_error_of("[[step]]\naction = \"idle\"\n[[step]]\naction = "
                                     "\"fasten\"\nbolt = \"B4\"\n");
  EXPECT_EQ(not_due.line(), 3);
  EXPECT_EQ(not_due.key(), "step[1].bolt");
  EXPECT_NE(std::string(not_due.what()).find("B1 is due"), std::string::npos) << not_due.what();

  const auto due = plan_error_of("[[step]]\naction = \"attempt\"\nbolt = \"B1\"\n");
  EXPECT_EQ(due.key(), "step[0].bolt");

  const auto unknown = plan_error_of("[[step]]\naction = \"freerun\"\nbolt = \"B99\"\n");
  EXPECT_EQ(unknown.key(), "step[0].bolt");
  EXPECT_NE(std::string(unknown.what()).find("B99"), std::string::npos);
}

TEST(Scenario, IdealTurnsEveryErrorOff) {
  Scenario sc = load_scenario(kSource / "tools/scenarios/thesis_testbed.toml");
  sc.make_ideal();
  EXPECT_EQ(sc.imu.gyro_bias_dps + sc.imu.gyro_noise_dps + sc.imu.accel_noise_mg +
                sc.imu.gyro_lsb_dps + sc.imu.accel_lsb_mg + sc.encoder.slow_error_m +
                sc.encoder.dropout_probability + sc.timing.imu_jitter_ms,
            0.0);
}

} // namespace
} // namespace fastrack::sim
