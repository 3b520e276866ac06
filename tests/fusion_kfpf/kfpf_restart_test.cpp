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

TEST(KfPfRestart, RestartedWhileTheToolMovesItIsBackWithinFiveSecondsOfWalking) {
  // No rest to take the bias and tilt from: the motion gives them
  // (attitude_from_motion.hpp), with a bias as large as BROAD's IMU has.
  for (const double yaw0 : {-2.6, -1.0, 0.7, 2.4}) {
    test::SyntheticMotion m;
    m.yaw0 = yaw0;
    m.gyro_bias = Eigen::Vector3d(0.009, -0.006, 0.004);
    const double restart_s = m.rest_s + 3.0;
    const double until_s = restart_s + 5.0;
    const auto samples = test::make_samples(m, until_s);
    KfPf tracker(test::station_for(m), kfpf_params_for(20), 5);
    TrackerInit init;
    init.mode = InitMode::Unknown;
    tracker.reset(init);
    test::feed(tracker, samples, restart_s + 1.0, restart_s);
    EXPECT_FALSE(tracker.state().valid) << "heading " << yaw0 << " rad: valid before the fit";
    test::feed(tracker, samples, until_s, restart_s + 1.0);
    const auto& out = tracker.state();
    const OrientationError e = orientation_error(to_eigen(out.orientation), m.orientation(until_s));
    EXPECT_TRUE(out.valid) << "heading " << yaw0 << " rad";
    EXPECT_LT(e.heading * kDegPerRad, 5.0) << "heading " << yaw0 << " rad";
    EXPECT_LT(e.inclination * kDegPerRad, 2.0) << "heading " << yaw0 << " rad";
  }
}

} // namespace
} // namespace fastrack::fusion
