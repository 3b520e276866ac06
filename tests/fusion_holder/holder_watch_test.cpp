// HolderWatch on its own (debounce, prompt leaving, the tilt and radius checks, φ) and
// in the trackers on synthetic motion around the holder: seated at rest in the holder,
// out as soon as it is lifted, never for a pass through the holder, a hover at the wrong
// tilt or a rest beside it; the seat re-anchors a wrong heading.
#include "holder_motion.hpp"

#include <fastrack/core/units.hpp>
#include <fastrack/fusion/detectors/holder_watch.hpp>
#include <fastrack/fusion/trackers/kfpf/tracker_kfpf.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

namespace fastrack::fusion {
namespace {

HolderInputs seated_inputs(const StationModel& s, double t, double phi = 0.0) {
  const Eigen::Quaterniond q =
      s.holder->orientation * Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ());
  HolderInputs in;
  in.t = from_seconds(t);
  in.stationary = true;
  in.mean_force = q.conjugate() * Eigen::Vector3d(0, 0, s.gravity);
  in.force = in.mean_force;
  in.have_position = true;
  in.position = test::seated_point(s, phi);
  in.orientation = q;
  return in;
}

TEST(HolderWatch, SeatedOnlyAfterTheConditionsHeldForTheDebounce) {
  const StationModel s = test::holder_station();
  HolderWatch w(s);
  ASSERT_TRUE(w.available());
  double t = 0.0;
  for (; t < 0.29; t += 0.01) {
    w.update(seated_inputs(s, t));
    EXPECT_FALSE(w.seated()) << t;
  }
  HolderInputs moving = seated_inputs(s, t);
  moving.stationary = false; // one sample of motion: the debounce starts again
  w.update(moving);
  EXPECT_FALSE(w.seated());
  const double restart = t + 0.01;
  bool anchored = false;
  for (t = restart; t < restart + 0.295; t += 0.01) {
    anchored = w.update(seated_inputs(s, t)) || anchored;
    EXPECT_FALSE(w.seated()) << t;
  }
  EXPECT_FALSE(anchored);
  EXPECT_TRUE(w.update(seated_inputs(s, restart + 0.31))); // seated: re-anchor now
  EXPECT_TRUE(w.seated());
  EXPECT_FALSE(w.update(seated_inputs(s, restart + 0.32))); // not every sample...
  EXPECT_TRUE(w.update(seated_inputs(s, restart + 1.32)));  // ...but every period
}

TEST(HolderWatch, LeavesOnTheFirstSampleOfMotionOrOutsideTheRadius) {
  const StationModel s = test::holder_station();
  auto seated_watch = [&] {
    HolderWatch w(s);
    for (double t = 0.0; t < 0.5; t += 0.01) {
      w.update(seated_inputs(s, t));
    }
    EXPECT_TRUE(w.seated());
    return w;
  };
  {
    HolderWatch w = seated_watch();
    HolderInputs in = seated_inputs(s, 0.5);
    in.rate = {0.0, 0.15, 0.0}; // turned
    w.update(in);
    EXPECT_FALSE(w.seated());
  }
  {
    HolderWatch w = seated_watch();
    HolderInputs in = seated_inputs(s, 0.5);
    in.force.z() += 0.8; // jerked up
    w.update(in);
    EXPECT_FALSE(w.seated());
  }
  {
    HolderWatch w = seated_watch();
    HolderInputs in = seated_inputs(s, 0.5);
    in.position.z() += 0.006; // lifted smoothly: the point moved off its rest
    w.update(in);
    EXPECT_FALSE(w.seated());
  }
  {
    HolderWatch w = seated_watch();
    HolderInputs in = seated_inputs(s, 0.5);
    in.have_position = false; // no balancer: no claim
    w.update(in);
    EXPECT_FALSE(w.seated());
  }
  {
    // The tracker's own stationary state dropping (its position test restarting on the
    // balancer's slow error) is no motion: still seated.
    HolderWatch w = seated_watch();
    HolderInputs in = seated_inputs(s, 0.5);
    in.stationary = false;
    in.position.x() += 0.001;
    w.update(in);
    EXPECT_TRUE(w.seated());
  }
}

TEST(HolderWatch, NotSeatedAtTheWrongTiltOrBesideTheHolder) {
  const StationModel s = test::holder_station();
  HolderWatch upright(s);
  HolderWatch beside(s);
  HolderWatch turned(s);
  for (double t = 0.0; t < 3.0; t += 0.01) {
    HolderInputs a = seated_inputs(s, t);
    a.mean_force = a.force = Eigen::Vector3d(0, 0, s.gravity); // tool z vertical, at the tip
    upright.update(a);
    EXPECT_FALSE(upright.seated());
    HolderInputs b = seated_inputs(s, t);
    b.position.y() += 0.035; // the seat's tilt, 35 mm beside the seat
    beside.update(b);
    EXPECT_FALSE(beside.seated());
    HolderInputs c = seated_inputs(s, t, 30.0 * kRadPerDeg); // more turned than the seat allows
    turned.update(c);
    EXPECT_FALSE(turned.seated());
  }
}

TEST(HolderWatch, PoseCarriesTheTurnAboutTheToolAxis) {
  const StationModel s = test::holder_station();
  HolderWatch w(s);
  const double phi = 6.0 * kRadPerDeg;
  for (double t = 0.0; t < 0.5; t += 0.01) {
    w.update(seated_inputs(s, t, phi));
  }
  ASSERT_TRUE(w.seated());
  EXPECT_NEAR(w.pose().phi, phi, 1e-6);
  const Eigen::Quaterniond truth =
      s.holder->orientation * Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ());
  EXPECT_LT(w.pose().orientation.angularDistance(truth), 1e-6);
  EXPECT_LT((w.pose().position - test::seated_point(s, phi)).norm(), 1e-9);
}

TEST(HolderWatch, NeverSeatedWithoutAHolder) {
  StationModel s = test::holder_station();
  const StationModel with = s;
  s.holder.reset();
  HolderWatch w(s);
  EXPECT_FALSE(w.available());
  for (double t = 0.0; t < 2.0; t += 0.01) {
    EXPECT_FALSE(w.update(seated_inputs(with, t)));
    EXPECT_FALSE(w.update_with_own_stillness(seated_inputs(with, t)));
    EXPECT_FALSE(w.seated());
  }
}

// ---- the trackers on synthetic motion ----

std::unique_ptr<Tracker> tracker_for(const std::string& name, const StationModel& s,
                                     const Eigen::Quaterniond& q0) {
  auto tracker = make_tracker(name, s, TrackerOptions{});
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation = q0;
  tracker->reset(init);
  return tracker;
}

class TrackerHolder : public ::testing::TestWithParam<std::string> {};

TEST_P(TrackerHolder, SeatedAtRestInTheHolderAndOutAsSoonAsItIsLifted) {
  const StationModel s = test::holder_station();
  const Eigen::Quaterniond q = s.holder->orientation;
  const Eigen::Vector3d seat = test::seated_point(s);
  const double lift_at = 4.0;
  test::MotionFeed feed(
      [&](double t) {
        return test::Pose{seat + Eigen::Vector3d(0, 0, 0.10 * test::blend(t, lift_at, 1.2)), q};
      },
      s.gravity);
  auto tracker = tracker_for(GetParam(), s, q);
  double seated_at = -1.0;
  double left_at = -1.0;
  feed.run(*tracker, 6.0, [&](double t, const TrackState& st, const test::Pose&) {
    if (st.in_holder && seated_at < 0.0) {
      seated_at = t;
    }
    if (!st.in_holder && seated_at >= 0.0 && left_at < 0.0) {
      left_at = t;
    }
  });
  ASSERT_GE(seated_at, 0.0) << GetParam() << " never reported the holder";
  EXPECT_LE(seated_at, 2.5) << GetParam(); // its still time + 0.3 s (ekf: + its rest second)
  ASSERT_GE(left_at, lift_at) << GetParam();
  // A minimum-jerk lift of 100 mm in 1.2 s: out within 0.25 s (≈ 4 mm of lift).
  EXPECT_LE(left_at, lift_at + 0.25) << GetParam();
}

TEST_P(TrackerHolder, NotForAPassThroughTheHolderNorAHoverBesideIt) {
  const StationModel s = test::holder_station();
  const Eigen::Quaterniond q = s.holder->orientation;
  const Eigen::Vector3d seat = test::seated_point(s);
  // Rest 2 s well above the holder, swing down through the seat pose (at 0.06 m/s,
  // inside the 30 mm radius for a second) and up the other side, rest there, come back
  // to hover 40 mm above the seat at the seat's tilt, then upright right at it.
  const Eigen::Quaterniond upright = Eigen::Quaterniond::Identity();
  auto path = [&](double t) {
    test::Pose pose{seat + Eigen::Vector3d(-0.15, 0.0, 0.06), q};
    if (t > 2.0 && t <= 12.0) {
      const double u = 0.4 * (t - 7.0); // −2 … 2 rad, through the seat at t = 7 s
      const double w = test::blend(t, 2.0, 1.0) * (1.0 - test::blend(t, 11.0, 1.0));
      pose.p = seat + Eigen::Vector3d(0.15 * std::sin(u) * w + (1.0 - w) * 0.15 * std::sin(u), 0.0,
                                      0.06 * (1.0 - std::cos(u)));
    } else if (t > 12.0) {
      const double a = test::blend(t, 13.0, 1.5);
      const double b = test::blend(t, 18.0, 1.5);
      const Eigen::Vector3d end =
          seat + Eigen::Vector3d(0.15 * std::sin(2.0), 0.0, 0.06 * (1.0 - std::cos(2.0)));
      pose.p =
          end + a * (seat + Eigen::Vector3d(0, 0, 0.04) - end) + b * Eigen::Vector3d(0, 0, -0.04);
      pose.q = q.slerp(b, upright);
    }
    return pose;
  };
  test::MotionFeed feed(path, s.gravity);
  auto tracker = tracker_for(GetParam(), s, q);
  int seated = 0;
  bool passed_inside = false;
  feed.run(*tracker, 24.0, [&](double t, const TrackState& st, const test::Pose& truth) {
    if (st.in_holder) {
      ++seated;
      ADD_FAILURE() << GetParam() << " in_holder at " << t;
    }
    const Eigen::Vector3d tip = truth.p + truth.q * s.tip_offset;
    passed_inside = passed_inside || (tip - s.holder->tip).norm() < 0.02;
  });
  EXPECT_TRUE(passed_inside); // the path does go through the seat
  EXPECT_EQ(seated, 0);
}

TEST_P(TrackerHolder, TheSeatReanchorsAWrongHeading) {
  const StationModel s = test::holder_station();
  const Eigen::Quaterniond q = s.holder->orientation;
  const Eigen::Vector3d seat = test::seated_point(s);
  // Rest 2 s 120 mm above the seat, put down in 1.5 s, rest in the holder.
  test::MotionFeed feed(
      [&](double t) {
        return test::Pose{seat + Eigen::Vector3d(0, 0, 0.12 * (1.0 - test::blend(t, 2.0, 1.5))), q};
      },
      s.gravity);
  // Started 15° off in heading: what a drifted cycle leaves.
  const Eigen::Quaterniond wrong =
      Eigen::Quaterniond(Eigen::AngleAxisd(15.0 * kRadPerDeg, Eigen::Vector3d::UnitZ())) * q;
  auto tracker = tracker_for(GetParam(), s, wrong);
  double error_before = -1.0;
  double error_seated = -1.0;
  feed.run(*tracker, 8.0, [&](double, const TrackState& st, const test::Pose& truth) {
    const double e = to_eigen(st.orientation).angularDistance(truth.q) / kRadPerDeg;
    if (!st.in_holder) {
      error_before = e;
    } else {
      error_seated = e;
    }
  });
  ASSERT_GE(error_seated, 0.0) << GetParam() << " never seated";
  EXPECT_GT(error_before, 5.0) << GetParam(); // the approach alone did not repair it
  EXPECT_LT(error_seated, 1.0) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Trackers, TrackerHolder, ::testing::Values("kfpf", "kf-fuzzy", "ekf"),
                         [](const auto& p) {
                           std::string n = p.param;
                           std::erase(n, '-');
                           return n;
                         });

} // namespace
} // namespace fastrack::fusion
