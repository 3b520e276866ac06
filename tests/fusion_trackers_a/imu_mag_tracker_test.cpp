// Tracker `imu-mag` (Option 1) on a synthetic tool moving between bolts.
#include "station_fixture.hpp"

#include <fastrack/fusion/trackers/tracker_imu_mag.hpp>

#include <gtest/gtest.h>

namespace fastrack::fusion {
namespace {

using namespace test;

// The IMU-only system needs the tool to rest on each bolt for Rule 4-1's second before
// the rundown (ZUPT and tilt correction, §4.4.1): otherwise a 0.1° tilt error from the
// gyro's noise misplaces gravity by 0.02 m/s², ~50 mm over a 2 s leg.
constexpr double kSettle = 1.3;

void expect_three_bolts(const RunResult& r, double max_tip_error) {
  ASSERT_EQ(r.events.size(), 3u);
  const std::array<BoltIndex, 3> expected{0, 1, 3};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.events[i].bolt, expected[i]) << "fastening " << i;
    EXPECT_EQ(r.events[i].fastening_index, static_cast<int>(i));
    EXPECT_FALSE(r.events[i].provisional);
  }
  // (4-31): the side bolt's axis differs, so only it passes the axis gate at B3.
  EXPECT_EQ(r.events[2].candidates, std::vector<BoltIndex>{3});
  ASSERT_EQ(r.tip_error_before_fastening.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    std::printf("imu-mag: tip error before fastening %zu: %.1f mm\n", i,
                1000 * r.tip_error_before_fastening[i]);
    EXPECT_LT(r.tip_error_before_fastening[i], max_tip_error) << "fastening " << i;
  }
}

TEST(ImuMagTracker, IdentifiesEachBoltWithAccelerationOnlyFastening) {
  const StationModel s = two_bolt_station();
  const SyntheticRun run = simulate(s, start_pose(), three_fastenings(s, kSettle));
  TrackerOptions options;
  options.use_magnetometer = false;
  auto tracker = make_imu_mag_tracker(s, options);
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation = start_pose().q;
  init.position = start_pose().p;
  tracker->reset(init);
  const RunResult r = replay(*tracker, run, s);
  expect_three_bolts(r, 0.02);
  EXPECT_GT(r.stationary_samples, 50); // the first hold is recognised (Rule 4-1)
  EXPECT_EQ(tracker->name(), "imu-mag");
}

TEST(ImuMagTracker, IdentifiesEachBoltWithTheMagnetometerRules) {
  StationModel s = two_bolt_station();
  s.imu_rate_hz = 200.0; // the rate of the thesis' Ch. 4 experiments (0.1 s × 200 Hz)
  MotionOptions o;
  o.rate_hz = 200.0;
  o.vibration = 4.0; // the IMU at the damped bottom of the tool (§4.4.3)
  o.seed = 2;
  const SyntheticRun run = simulate(s, start_pose(), three_fastenings(s, kSettle), o);
  TrackerOptions options;
  options.use_magnetometer = true;
  auto tracker = make_imu_mag_tracker(s, options);
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation = start_pose().q;
  init.position = start_pose().p;
  tracker->reset(init);
  expect_three_bolts(replay(*tracker, run, s), 0.02);
}

TEST(ImuMagTracker, ZuptAndBoltResetKeepDriftFromAccumulating) {
  const StationModel s = two_bolt_station();
  MotionOptions o;
  o.seed = 3;
  const SyntheticRun run = simulate(s, start_pose(), three_fastenings(s, kSettle), o);
  // An accelerometer bias the calibration missed: 0.03 m/s² on x.
  SyntheticRun biased = run;
  for (auto& sample : biased.imu) {
    sample.accel[0] += 0.03;
  }
  ImuMagParams params;
  params.use_magnetometer = false;
  ImuMagTracker tracker(s, params);
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation = start_pose().q;
  init.position = start_pose().p;
  tracker.reset(init);
  const RunResult r = replay(tracker, biased, s);
  ASSERT_EQ(r.events.size(), 3u);
  EXPECT_EQ(r.events[0].bolt, 0);
  EXPECT_EQ(r.events[2].bolt, 3);
  // Each leg starts from a bolt reset (4-33): the error stays that of one leg instead of
  // growing with the square of the whole run's time.
  for (std::size_t i = 0; i < 3; ++i) {
    std::printf("imu-mag, 0.03 m/s² accelerometer bias: tip error before fastening %zu: %.1f mm\n",
                i, 1000 * r.tip_error_before_fastening[i]);
    EXPECT_LT(r.tip_error_before_fastening[i], 0.06) << i; // one leg: ½·(bias seen as tilt)·t²
  }
}

TEST(ImuMagTracker, HolderResetRestoresThePose) {
  StationModel s = two_bolt_station();
  HolderModel holder;
  holder.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(50 * kRadPerDeg, Eigen::Vector3d::UnitY()));
  holder.tip = {0.3, 0.1, 0.2};
  s.holder = holder;
  Pose seated;
  seated.q = holder.orientation * Eigen::AngleAxisd(6 * kRadPerDeg, Eigen::Vector3d::UnitZ());
  seated.p = holder.tip - seated.q * s.tip_offset;
  const SyntheticRun run = simulate(s, seated, {{Segment::Hold, 3.0, {}, -1}});
  ImuMagTracker tracker(s, ImuMagParams{});
  TrackerInit init; // Unknown: tilt from gravity, position unknown (origin)
  tracker.reset(init);
  bool in_holder = false;
  for (const auto& sample : run.imu) {
    tracker.update_imu(sample);
    in_holder = in_holder || tracker.state().in_holder;
  }
  EXPECT_TRUE(in_holder);
  EXPECT_LT(to_eigen(tracker.state().orientation).angularDistance(seated.q), 0.5 * kRadPerDeg);
  EXPECT_LT((tracker.state().tip - holder.tip).norm(), 0.005);
}

} // namespace
} // namespace fastrack::fusion
