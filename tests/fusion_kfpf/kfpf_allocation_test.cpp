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

} // namespace
} // namespace fastrack::fusion
