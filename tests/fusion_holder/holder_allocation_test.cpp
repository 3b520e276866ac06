// No heap allocation per sample while the tool is seated, re-anchored and taken out
// again (architecture.md, "Performance shape"): a counting global operator new over
// the updates of each position-aided tracker.
#include "holder_motion.hpp"

#include <fastrack/fusion/tracker.hpp>
#include <fastrack/testsupport/allocation_count.hpp>

#include <gtest/gtest.h>

#include <string>

namespace fastrack::fusion {
namespace {

TEST(HolderAllocation, NoAllocationPerSampleThroughSeatingAndLifting) {
  const StationModel s = test::holder_station();
  const Eigen::Quaterniond q = s.holder->orientation;
  const Eigen::Vector3d seat = test::seated_point(s);
  // Above the seat, down into it, 3 s seated (anchored at least twice), lifted, again.
  auto height = [](double t) {
    const double u = std::fmod(t, 8.0);
    return 0.10 * (1.0 - test::blend(u, 1.0, 1.5)) + 0.10 * test::blend(u, 6.0, 1.2);
  };
  for (const std::string name : {"kfpf", "kf-fuzzy", "ekf"}) {
    auto tracker = make_tracker(name, s, TrackerOptions{});
    TrackerInit init;
    init.mode = InitMode::Known;
    init.orientation = q;
    tracker->reset(init);
    test::MotionFeed feed(
        [&](double t) {
          return test::Pose{seat + Eigen::Vector3d(0, 0, height(t)), q};
        },
        s.gravity);
    int seatings = 0;
    bool was = false;
    auto count = [&](double, const TrackState& st, const test::Pose&) {
      seatings += st.in_holder && !was ? 1 : 0;
      was = st.in_holder;
    };
    feed.run(*tracker, 8.0, count); // the first cycle: everything sized
    const long before = testsupport::allocations();
    feed.run(*tracker, 24.0, count); // two more seatings and lifts
    EXPECT_EQ(testsupport::allocations() - before, 0) << name;
    EXPECT_EQ(seatings, 3) << name;
  }
}

} // namespace
} // namespace fastrack::fusion
