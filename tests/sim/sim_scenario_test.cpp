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
                           "operator_errors.toml", "twelve_bolt_operator_errors.toml",
                           "tilted_faces.toml", "vertical_face.toml", "twelve_bolt_pivot.toml"}) {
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

  // A pivot needs the bolt its cup sits on, and a tilt the cup can hold.
  EXPECT_EQ(error_of("[[step]]\naction = \"pivot\"\n").key(), "step[0].bolt");
  const auto tilt = error_of("[[step]]\naction = \"pivot\"\nbolt = \"B1\"\ntilt = 60\n");
  EXPECT_EQ(tilt.line(), 4);
  EXPECT_EQ(tilt.key(), "step[0].tilt");
  EXPECT_EQ(error_of("[[step]]\naction = \"idle\"\ntilt = 10\n").key(), "step[0].tilt");

  const auto syntax = error_of("[[step]]\naction = \n");
  EXPECT_EQ(syntax.line(), 2);

  EXPECT_EQ(error_of("name = \"no steps\"\n").key(), "step");
}

TEST(Scenario, MotorProfilesAndTheirKeys) {
  // The bundled scenarios use more than one profile.
  EXPECT_EQ(load_scenario(kSource / "tools/scenarios/tilted_faces.toml").motor.profile,
            MotorProfile::Electric);
  EXPECT_EQ(load_scenario(kSource / "tools/scenarios/vertical_face.toml").motor.profile,
            MotorProfile::Pulse);
  const Scenario sc = parse_scenario(R"([motor]
profile = "pulse"
rundown_rms = 3.5
pulse_hz = 25
pulse_ring_s = 0.01
pause_rate_hz = 0.5
pause_max_s = 0.25
tones_hz = [150, 40]
[[step]]
action = "idle"
)",
                                     "sc.toml", "/x");
  EXPECT_EQ(sc.motor.profile, MotorProfile::Pulse);
  EXPECT_DOUBLE_EQ(sc.motor.rundown_rms, 3.5);
  EXPECT_DOUBLE_EQ(sc.motor.pulse_hz, 25.0);
  EXPECT_DOUBLE_EQ(sc.motor.pause_max_s, 0.25);
  EXPECT_DOUBLE_EQ(sc.motor.tones_hz[0], 150.0);
  // The writer's text reads back to the same motor.
  const Scenario again = parse_scenario(format_scenario(sc), "again.toml", "/x");
  EXPECT_EQ(again.motor.profile, MotorProfile::Pulse);
  EXPECT_DOUBLE_EQ(again.motor.pulse_ring_s, 0.01);

  struct Bad {
    const char* text;
    int line;
    const char* key;
    const char* says;
  };
  for (const Bad& b : {
           Bad{"[motor]\nprofile = \"diesel\"\n", 2, "motor.profile", "electric"},
           Bad{"[motor]\nprofile = 3\n", 2, "motor.profile", "string"},
           Bad{"[motor]\nrundown_rms = -1\n", 2, "motor.rundown_rms", "negative"},
           Bad{"[motor]\ntones_hz = [100]\n", 2, "motor.tones_hz", "2 numbers"},
           Bad{"[motor]\ntones_hz = [100, 0]\n", 2, "motor.tones_hz", "positive"},
           Bad{"[motor]\nbroadband_fraction = 1.5\n", 2, "motor.broadband_fraction", "0..1"},
           Bad{"[motor]\npulse_hz = 0\n", 2, "motor.pulse_hz", "positive"},
           Bad{"[motor]\npulse_hz = 500\n", 2, "motor.pulse_hz", "at most 100"},
           Bad{"[motor]\npulse_ring_s = 0\n", 2, "motor.pulse_ring_s", "positive"},
           Bad{"[motor]\npause_max_s = 2\n", 2, "motor.pause_max_s", "at most 1"},
           Bad{"[motor]\npause_rate = 1\n", 2, "motor.pause_rate", "unknown key"},
       }) {
    const auto e = error_of(std::string(b.text) + "[[step]]\naction = \"idle\"\n");
    EXPECT_EQ(e.line(), b.line) << b.text;
    EXPECT_EQ(e.key(), b.key) << b.text;
    EXPECT_NE(std::string(e.what()).find(b.says), std::string::npos) << e.what();
  }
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
