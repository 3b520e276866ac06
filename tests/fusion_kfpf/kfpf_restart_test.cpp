// A restart in the middle of a cycle (issue 10): stationd comes back, asks the
// operator to re-seat the tool or to touch the last done bolt (a rest), and the
// KF-PF starts again knowing nothing of the heading. It must reacquire within
// one ordinary move, 5 s of walking motion, whatever the heading it comes back to.
#include "kfpf_fixture.hpp"

#include <fastrack/core/units.hpp>
#include <fastrack/fusion/quaternion.hpp>

#include <gtest/gtest.h>

#include <algorithm>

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

TEST(KfPfRestart, AHolderStartWithTheToolInTheHandIsNotTakenForTheHolder) {
  // stationd starts from the holder wherever the station has one; after a restart the
  // tool may be in the operator's hand, resting or moving. The rest's tilt and the
  // balancer's point are not the seated ones, so nothing is known of the pose: the
  // track stays not valid until the cloud has acquired, and is then right.
  for (const double restart_s : {0.0, 5.0}) { // resting in the hand; moving
    test::SyntheticMotion m;
    m.gyro_bias = Eigen::Vector3d(0.009, -0.006, 0.004);
    StationModel station = test::station_for(m);
    HolderModel holder;
    // At the tilt the tool rests at in the hand, another heading: only the balancer's
    // point tells the two apart.
    holder.orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()) * m.orientation(0.0));
    holder.tip = Eigen::Vector3d(0.8, 0.4, 0.9);
    station.holder = holder;
    const double until_s = std::max(restart_s, m.rest_s) + 6.0;
    const auto samples = test::make_samples(m, until_s);
    KfPf tracker(station, kfpf_params_for(20), 5);
    TrackerInit init;
    init.mode = InitMode::Holder;
    tracker.reset(init);
    bool valid_and_wrong = false;
    double t_fed = restart_s;
    while (t_fed < until_s) {
      test::feed(tracker, samples, t_fed + 0.1, t_fed);
      t_fed += 0.1;
      const auto& out = tracker.state();
      const double error =
          orientation_error(to_eigen(out.orientation), m.orientation(t_fed)).total * kDegPerRad;
      valid_and_wrong = valid_and_wrong || (out.valid && error > 10.0);
    }
    const auto& out = tracker.state();
    const OrientationError e = orientation_error(to_eigen(out.orientation), m.orientation(until_s));
    EXPECT_FALSE(valid_and_wrong) << "restart at " << restart_s << " s: took the holder's pose";
    EXPECT_FALSE(out.in_holder) << "restart at " << restart_s << " s";
    EXPECT_TRUE(out.valid) << "restart at " << restart_s << " s";
    EXPECT_LT(e.heading * kDegPerRad, 5.0) << "restart at " << restart_s << " s";
    EXPECT_LT(e.inclination * kDegPerRad, 2.0) << "restart at " << restart_s << " s";
  }
}

} // namespace
} // namespace fastrack::fusion
