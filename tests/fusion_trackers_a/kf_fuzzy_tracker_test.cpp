// Tracker `kf-fuzzy` (Option 2) on a synthetic tool moving between bolts.
#include "station_fixture.hpp"

#include <fastrack/fusion/trackers/tracker_kf_fuzzy.hpp>

#include <gtest/gtest.h>

namespace fastrack::fusion {
namespace {

using namespace test;

TrackerInit known(const Eigen::Quaterniond& q) {
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation = q;
  return init;
}

TEST(KfFuzzyTracker, IdentifiesEachBoltAndKeepsTheTipAccurate) {
  const StationModel s = two_bolt_station();
  const SyntheticRun run = simulate(s, start_pose(), three_fastenings(s));
  auto tracker = make_kf_fuzzy_tracker(s, TrackerOptions{});
  tracker->reset(known(start_pose().q));
  const RunResult r = replay(*tracker, run, s);
  ASSERT_EQ(r.events.size(), 3u);
  const std::array<BoltIndex, 3> expected{0, 1, 3};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.events[i].bolt, expected[i]) << "fastening " << i;
    EXPECT_FALSE(r.events[i].provisional);
    std::printf("kf-fuzzy: tip error before fastening %zu: %.1f mm\n", i,
                1000 * r.tip_error_before_fastening[i]);
    EXPECT_LT(r.tip_error_before_fastening[i], 0.015) << "fastening " << i;
  }
  // At B1 the decoy B2 (40 mm away) also passes the gate (5-17): the fuzzy output decides.
  EXPECT_EQ(r.events[1].candidates.size(), 2u);
  EXPECT_GT(r.stationary_samples, 100); // the holds are recognised (Rules 5-1, 5-2)
  EXPECT_EQ(tracker->name(), "kf-fuzzy");
  EXPECT_TRUE(tracker->state().valid);
}

TEST(KfFuzzyTracker, BoltCorrectionRemovesAnInitialHeadingError) {
  const StationModel s = two_bolt_station();
  const SyntheticRun run = simulate(s, start_pose(), three_fastenings(s));
  // Start 12° off in heading: the tip is ~35 mm off until the first bolt (5-19).
  const Eigen::Quaterniond wrong =
      Eigen::Quaterniond(Eigen::AngleAxisd(12 * kRadPerDeg, Eigen::Vector3d::UnitZ())) *
      start_pose().q;
  KfFuzzyTracker tracker(s, KfFuzzyParams{});
  tracker.reset(known(wrong));
  const RunResult r = replay(tracker, run, s);
  ASSERT_EQ(r.events.size(), 3u);
  EXPECT_EQ(r.events[0].bolt, 0); // the gate alone (Rule 5-8)
  EXPECT_EQ(r.events[0].candidates.size(), 1u);
  EXPECT_GT(r.tip_error_before_fastening[0], 0.02);
  EXPECT_EQ(r.events[1].bolt, 1);
  EXPECT_LT(r.tip_error_before_fastening[1], 0.015); // corrected at B0
  EXPECT_LT(r.tip_error_before_fastening[2], 0.015);
}

TEST(KfFuzzyTracker, SpinningOnTheWireIsNotStationary) {
  const StationModel s = two_bolt_station();
  Pose spun = start_pose();
  std::vector<Segment> script{{Segment::Hold, 1.5, {}, -1}};
  // Turn about the vertical through the tracked point, the balancer reading unchanged.
  for (int i = 1; i <= 6; ++i) {
    Pose to = spun;
    to.q = Eigen::Quaterniond(Eigen::AngleAxisd(i * 60 * kRadPerDeg, Eigen::Vector3d::UnitZ())) *
           start_pose().q;
    script.push_back({Segment::Move, 0.5, to, -1});
  }
  const SyntheticRun run = simulate(s, start_pose(), script);
  KfFuzzyTracker tracker(s, KfFuzzyParams{});
  tracker.reset(known(start_pose().q));
  int stationary_while_spinning = 0;
  for (std::size_t k = 0; k < run.imu.size(); ++k) {
    tracker.update_imu(run.imu[k]);
    tracker.update_position(run.position[k]);
    if (seconds(run.imu[k].t) > 1.7) {
      stationary_while_spinning += tracker.state().stationary ? 1 : 0;
    }
  }
  EXPECT_EQ(stationary_while_spinning, 0);
  // The gyro carried the heading through the spin.
  EXPECT_LT(to_eigen(tracker.state().orientation).angularDistance(run.truth.back().pose.q),
            2 * kRadPerDeg);
}

} // namespace
} // namespace fastrack::fusion
