// No heap allocation per sample (architecture.md, "Performance shape"): a
// counting global operator new over many update calls of a running KF-PF.
#include "synthetic_motion.hpp"

#include <fastrack/fusion/trackers/kfpf/tracker_kfpf.hpp>
#include <fastrack/testsupport/allocation_count.hpp>

#include <gtest/gtest.h>

namespace fastrack::fusion {
namespace {

TEST(KfPfAllocation, NoAllocationPerSample) {
  test::SyntheticMotion m;
  m.rest_s = 1.5;
  const auto samples = test::make_samples(m, 12.0);
  StationModel station;
  station.gravity = m.gravity;
  // Bolts present (hypotheses are described every sample), none reached.
  BoltModel far;
  far.id = "B1";
  far.position = {5.0, 5.0, 0.0};
  station.bolts.push_back(far);
  station.sequence = {0};
  for (int n : {20, 80}) {
    KfPf tracker(station, kfpf_params_for(n), 2);
    TrackerInit init;
    init.mode = InitMode::Known;
    init.orientation = m.orientation(0.0);
    tracker.reset(init);
    std::size_t j = 0;
    std::size_t i = 0;
    auto feed = [&](std::size_t until) {
      for (; i < until; ++i) {
        while (j < samples.positions.size() && samples.positions[j].t <= samples.imu[i].t) {
          tracker.update_position(samples.positions[j++]);
        }
        tracker.update_imu(samples.imu[i]);
      }
    };
    feed(samples.imu.size() / 3); // through the rest and into the motion
    const long before = testsupport::allocations();
    feed(samples.imu.size()); // thousands of samples, dozens of windows
    EXPECT_EQ(testsupport::allocations() - before, 0) << n << " particles";
    EXPECT_TRUE(tracker.state().valid);
    EXPECT_FALSE(tracker.state().stationary);
  }
}

TEST(KfPfAllocation, NoAllocationPerSampleAfterARestartInMotion) {
  // The start without a rest keeps its samples in buffers reserved at reset and fits
  // once (attitude_from_motion.hpp); after that the tracker allocates nothing.
  test::SyntheticMotion m;
  m.rest_s = 0.5;
  const auto samples = test::make_samples(m, 14.0);
  StationModel station;
  station.gravity = m.gravity;
  station.imu_rate_hz = m.imu_rate_hz;
  KfPf tracker(station, kfpf_params_for(20), 2);
  TrackerInit init;
  init.mode = InitMode::Unknown;
  tracker.reset(init);
  std::size_t j = 0;
  std::size_t i = 0;
  auto feed = [&](double until_s) {
    for (; i < samples.imu.size() && seconds(samples.imu[i].t) <= until_s; ++i) {
      while (j < samples.positions.size() && samples.positions[j].t <= samples.imu[i].t) {
        if (seconds(samples.positions[j].t) > 2.0) {
          tracker.update_position(samples.positions[j]);
        }
        ++j;
      }
      if (seconds(samples.imu[i].t) > 2.0) { // the restart: the tool has been moving
        tracker.update_imu(samples.imu[i]);
      }
    }
  };
  const long at_reset = testsupport::allocations();
  feed(4.5); // the 2 s of samples kept, before the fit
  EXPECT_EQ(testsupport::allocations() - at_reset, 0) << "while keeping the samples";
  feed(8.0); // the fit, and the cloud's first windows
  const long before = testsupport::allocations();
  feed(14.0);
  EXPECT_EQ(testsupport::allocations() - before, 0);
  EXPECT_TRUE(tracker.state().valid);
}

} // namespace
} // namespace fastrack::fusion
