// A restart in the middle of a cycle (issue 10): stationd comes back, asks the
// operator to re-seat the tool or to touch the last done bolt (a rest), and the
// KF-PF starts again knowing nothing of the heading. It must reacquire within
// one ordinary move, 5 s of walking motion, whatever the heading it comes back to.
#include "kfpf_fixture.hpp"

#include <fastrack/core/units.hpp>
#include <fastrack/fusion/quaternion.hpp>

#include <gtest/gtest.h>

namespace fastrack::fusion {
namespace {

TEST(KfPfRestart, AfterTheRestItAsksForTheHeadingIsBackWithinFiveSecondsOfWalking) {
  for (const double yaw0 : {-2.6, -1.0, 0.7, 2.4}) {
    test::SyntheticMotion m;
    m.yaw0 = yaw0;
    const auto samples = test::make_samples(m, m.rest_s + 5.0);
    KfPf tracker(test::station_for(m), kfpf_params_for(20), 5);
    TrackerInit init;
    init.mode = InitMode::Unknown;
    tracker.reset(init);
    const double until_s = m.rest_s + 5.0;
    test::feed(tracker, samples, until_s);
    const auto& out = tracker.state();
    const OrientationError e = orientation_error(to_eigen(out.orientation), m.orientation(until_s));
    EXPECT_TRUE(out.valid) << "heading " << yaw0 << " rad";
    EXPECT_LT(e.heading * kDegPerRad, 5.0) << "heading " << yaw0 << " rad";
    EXPECT_LT(e.inclination * kDegPerRad, 2.0) << "heading " << yaw0 << " rad";
  }
}

} // namespace
} // namespace fastrack::fusion
