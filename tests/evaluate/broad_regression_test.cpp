// BROAD regression (tests/evaluate): the KF-PF and the EKF once over each of the
// two BROAD sessions, gyro + accelerometer only, positions from the balancer
// frames, asserting the acceptance figures; the JSON report and the
// trace that `fastrack evaluate` writes; a session without truth.csv.
#include <fastrack/evaluate/evaluation.hpp>
#include <fastrack/evaluate/report.hpp>
#include <fastrack/testsupport/temp_dir.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace fastrack::evaluate {
namespace {

namespace fs = std::filesystem;

const fs::path kBroad = fs::path(FASTRACK_SHARED_DIR) / "data" / "broad";
const fs::path kRotation = kBroad / "01_undisturbed_slow_rotation_A";
const fs::path kTranslation = kBroad / "15_undisturbed_fast_translation_A";

EvaluationOptions options_for(const std::string& tracker, InitChoice init) {
  EvaluationOptions options;
  options.tracker = tracker;
  options.particles = 20;
  options.init = init;
  return options;
}

/// One run per (session, tracker, init) for the whole test program.
const EvaluationReport& report(const fs::path& session, const std::string& tracker,
                               InitChoice init = InitChoice::Truth) {
  static std::map<std::string, EvaluationReport> cache;
  const std::string key =
      session.string() + "|" + tracker + "|" + std::to_string(static_cast<int>(init));
  auto it = cache.find(key);
  if (it == cache.end()) {
    it = cache.emplace(key, evaluate_session(session, options_for(tracker, init))).first;
  }
  return it->second;
}

using testsupport::TempDir;

double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) {
    ADD_FAILURE() << "no key " << key << " in " << json.substr(0, 200);
    return 0.0;
  }
  return std::stod(json.substr(at + key.size() + 3));
}

TEST(BroadRegression, RotationTrialKfPfBeatsTheEkfAndKeepsTheInclination) {
  const auto& kfpf = report(kRotation, "kfpf");
  const auto& ekf = report(kRotation, "ekf");
  ASSERT_TRUE(kfpf.scored);
  EXPECT_EQ(kfpf.scored_rule, "truth rows with state 'moving'");
  EXPECT_GT(kfpf.scored_samples, 30000);
  EXPECT_EQ(kfpf.samples, 56940);
  // Rotation about the sensed point: heading is unobservable, the inclination is not.
  EXPECT_LT(kfpf.total.rmse_deg, ekf.total.rmse_deg);
  EXPECT_LE(kfpf.inclination.rmse_deg, 1.5);
}

TEST(BroadRegression, TranslationTrialMeetsTheAccuracyTarget) {
  const auto& ekf = report(kTranslation, "ekf");
  TempDir dir;
  EvaluationOptions options = options_for("kfpf", InitChoice::Truth);
  options.trace = dir.path() / "trace.csv";
  const EvaluationReport kfpf = evaluate_session(kTranslation, options);
  std::ostringstream json;
  write_json(kfpf, json);
  const std::string out = json.str();
  for (const char* key :
       {"orientation_rmse_deg", "orientation_max_deg", "tip_rmse_mm", "tip_at_bolts",
        "sequence_truth", "sequence_identified", "sequence_correct", "ns_per_sample", "samples"}) {
    EXPECT_NE(out.find(std::string("\"") + key + "\":"), std::string::npos) << key;
  }
  const double rmse = json_number(out, "orientation_rmse_deg");
  EXPECT_LE(rmse, 2.0);
  EXPECT_LT(rmse, ekf.total.rmse_deg);
  EXPECT_LE(json_number(out, "inclination_rmse_deg"), 1.5);
  EXPECT_EQ(json_number(out, "samples"), 52556.0);
  EXPECT_GT(json_number(out, "ns_per_sample"), 0.0);
  // The trace: header and one row per IMU sample.
  std::ifstream in(*options.trace);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "t,qw,qx,qy,qz,px,py,pz,tipx,tipy,tipz");
  long rows = 0;
  while (std::getline(in, line)) {
    ++rows;
  }
  EXPECT_EQ(rows, 52556);
}

TEST(BroadRegression, TranslationTrialFromAnUnknownStart) {
  const auto& unknown = report(kTranslation, "kfpf", InitChoice::Unknown);
  EXPECT_GT(unknown.settled_samples, 20000);
  EXPECT_LE(unknown.total_after_settle.rmse_deg, 3.0);
}

TEST(Evaluate, SessionWithoutTruthIsTrackedAndTracedNotScored) {
  TempDir dir;
  const fs::path session = dir.path() / "session";
  fs::create_directory(session);
  fs::copy_file(kTranslation / "station.toml", session / "station.toml");
  // The first 5 s of each log.
  for (const char* name : {"imu.log", "can.log"}) {
    std::ifstream in(kTranslation / name);
    std::ofstream out(session / name);
    std::string line;
    while (std::getline(in, line) && line.compare(0, 12, "(1700000005.") < 0) {
      out << line << "\n";
    }
  }
  EvaluationOptions options = options_for("ekf", InitChoice::Unknown);
  options.trace = dir.path() / "t.csv";
  const EvaluationReport r = evaluate_session(session, options);
  std::ostringstream json;
  write_json(r, json);
  EXPECT_NE(json.str().find("\"scored\":false"), std::string::npos) << json.str();
  EXPECT_EQ(json.str().find("orientation_rmse_deg"), std::string::npos);
  EXPECT_GT(r.samples, 1000);
  EXPECT_TRUE(fs::exists(*options.trace));
  // --init truth cannot work without truth: a clear error naming truth.csv.
  options.init = InitChoice::Truth;
  try {
    evaluate_session(session, options);
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("truth.csv"), std::string::npos) << e.what();
  }
  options.tracker = "nonesuch";
  options.init = InitChoice::Unknown;
  try {
    evaluate_session(session, options);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nonesuch"), std::string::npos) << e.what();
  }
}

} // namespace
} // namespace fastrack::evaluate
