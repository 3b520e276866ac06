// Simulated acceptance, light enough for CI (tests/evaluate): sessions made with
// the simulator (tools/sim) into a per-test temporary folder, tracked and scored
// with evaluate_session, as `fastrack evaluate` does. The full sweeps are
// tools/acceptance/twelve-bolt-seeds (200 seeds) and testbed-tip-errors.
#include <fastrack/evaluate/evaluation.hpp>
#include <fastrack/sim/session_simulator.hpp>
#include <fastrack/testsupport/temp_dir.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace fastrack::evaluate {
namespace {

namespace fs = std::filesystem;

const fs::path kScenarios = fs::path(FASTRACK_SOURCE_DIR) / "tools" / "scenarios";

using testsupport::TempDir;

fs::path simulate(const TempDir& dir, const std::string& scenario, std::uint64_t seed) {
  sim::SimulationOptions options;
  options.scenario = kScenarios / scenario;
  options.out = dir.path() / (scenario + "-" + std::to_string(seed));
  options.seed = seed;
  sim::simulate_session(options);
  return options.out;
}

EvaluationReport run(const fs::path& session, const std::string& tracker, InitChoice init) {
  EvaluationOptions options;
  options.tracker = tracker;
  options.particles = 20;
  options.init = init;
  return evaluate_session(session, options);
}

/// The worst tip error at the start of a fastened bolt's rundown, mm.
double worst_fastened_tip_mm(const EvaluationReport& r) {
  double worst = 0.0;
  for (const auto& c : r.tip_at_bolts) {
    for (const auto& b : r.sequence_truth) {
      if (b == c.bolt) {
        worst = std::max(worst, c.error_total_mm);
      }
    }
  }
  return worst;
}

// Thesis §6.5.2: twelve bolts, some 40 mm apart, the initial orientation unknown.
TEST(SimulatedAcceptance, TwelveBoltsUnknownOrientationGiveTheFastenedSequence) {
  TempDir dir;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto session = simulate(dir, "twelve_bolt_unknown_orientation.toml", seed);
    const auto r = run(session, "kfpf", InitChoice::Unknown);
    ASSERT_EQ(r.sequence_truth.size(), 8u) << "seed " << seed;
    EXPECT_TRUE(r.sequence_correct) << "seed " << seed;
    EXPECT_EQ(r.sequence_identified, r.sequence_truth) << "seed " << seed;
  }
}

// Thesis Tables 6-3 and 5-4 with the 7 mm encoder error: kfpf within 8 mm and
// kf-fuzzy within 15 mm at every fastened bolt, sequence correct (one seed here).
TEST(SimulatedAcceptance, TestbedTipErrorsAtTheFastenedBolts) {
  TempDir dir;
  const auto session = simulate(dir, "thesis_testbed.toml", 1);
  const auto kfpf = run(session, "kfpf", InitChoice::Holder);
  ASSERT_EQ(kfpf.sequence_truth.size(), 5u);
  EXPECT_TRUE(kfpf.sequence_correct);
  EXPECT_LE(worst_fastened_tip_mm(kfpf), 8.0);
  const auto fuzzy = run(session, "kf-fuzzy", InitChoice::Holder);
  EXPECT_TRUE(fuzzy.sequence_correct);
  EXPECT_LE(worst_fastened_tip_mm(fuzzy), 15.0);
}

// The flick in operator_errors saturates the ±300 °/s gyro and the heading is
// lost: the track must never be valid with a wrong orientation (the interlock
// trusts a valid one), and an attempt whose tip is far off must see a track not
// valid. Before the flick every attempt sees a valid track.
TEST(SimulatedAcceptance, SaturatedGyroMakesTheTrackNotValidUntilReanchored) {
  TempDir dir;
  const auto session = simulate(dir, "operator_errors.toml", 1);
  const auto r = run(session, "kfpf", InitChoice::Holder);
  EXPECT_TRUE(r.sequence_correct);
  EXPECT_EQ(r.valid_wrong_samples, 0);
  EXPECT_GT(r.invalid_samples, 300); // more than the start-up rest: the flick
  ASSERT_FALSE(r.attempts.empty());
  EXPECT_TRUE(r.attempts.front().track_valid);
  bool some_not_valid = false;
  for (const auto& a : r.attempts) {
    if (a.error_mm > 25.0) {
      EXPECT_FALSE(a.track_valid) << "attempt " << a.attempt << " at " << a.bolt;
    }
    some_not_valid = some_not_valid || !a.track_valid;
  }
  EXPECT_TRUE(some_not_valid);
}

} // namespace
} // namespace fastrack::evaluate
