// The still window: a bolt is recorded once the tip has stayed within still_radius_m
// for window_s, as the mean with its spread and the mean axis; not again until the tip
// has left; never at the holder, never while fastening.
#include <fastrack/teach/bolt_teacher.hpp>
#include <fastrack/teach/taught_station.hpp>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <random>

namespace fastrack::teach {
namespace {

constexpr TimeNs kStep = 10'000'000; // 100 Hz
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

struct Track {
  TimeNs t = 0;
  std::mt19937 rng{7};
  TrackState at(const Eigen::Vector3d& tip, double noise_m = 0.0,
                const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ()) {
    std::normal_distribution<double> n(0.0, 1.0);
    TrackState s;
    s.t = (t += kStep);
    s.valid = true;
    s.tip = tip + noise_m * Eigen::Vector3d(n(rng), n(rng), n(rng));
    s.tool_axis = axis.normalized();
    return s;
  }
};

TEST(BoltTeacher, RecordsTheMeanOfAStillWindowOnceUntilTheTipLeaves) {
  BoltTeacher teacher;
  Track track;
  const Eigen::Vector3d bolt(-0.40, -0.34, 0.0);
  const Eigen::Vector3d tilted = Eigen::Vector3d(0.02, 0.0, 1.0).normalized();
  std::optional<TaughtBolt> got;
  for (int i = 0; i < 50 && !got; ++i) { // approach: moving 5 mm per sample
    got = teacher.update(track.at(bolt + Eigen::Vector3d(0, 0, 0.25 - 0.005 * i)));
  }
  EXPECT_FALSE(got);
  int samples = 0;
  while (!got && samples < 300) {
    got = teacher.update(track.at(bolt, 0.0004, tilted));
    ++samples;
  }
  ASSERT_TRUE(got);
  EXPECT_NEAR(samples, 81, 2); // 0.8 s at 100 Hz
  EXPECT_LT((got->position - bolt).norm(), 0.0003);
  EXPECT_NEAR(got->spread_m, 0.0004 * std::sqrt(3.0), 0.0002);
  EXPECT_LT((got->axis - tilted).norm(), 1e-9);
  EXPECT_GE(got->window_s, 0.8);
  // Still there: not recorded again.
  for (int i = 0; i < 200; ++i) {
    EXPECT_FALSE(teacher.update(track.at(bolt, 0.0004)));
  }
  EXPECT_TRUE(teacher.waiting_to_depart());
  // Gone and at the next bolt: recorded.
  const Eigen::Vector3d next = bolt + Eigen::Vector3d(0.1, 0, 0);
  std::optional<TaughtBolt> second;
  for (int i = 0; i < 200 && !second; ++i) {
    second = teacher.update(track.at(next, 0.0004));
  }
  ASSERT_TRUE(second);
  EXPECT_LT((second->position - next).norm(), 0.0003);
  // A re-teach of the same place when asked.
  teacher.rearm();
  std::optional<TaughtBolt> again;
  for (int i = 0; i < 200 && !again; ++i) {
    again = teacher.update(track.at(next, 0.0004));
  }
  EXPECT_TRUE(again);
}

TEST(BoltTeacher, IgnoresTheHolderFasteningAndAnInvalidTracker) {
  const Eigen::Vector3d holder(0.25, -0.30, 0.10);
  BoltTeacher teacher(TeachParams{}, holder);
  Track track;
  for (int i = 0; i < 300; ++i) {
    EXPECT_FALSE(teacher.update(track.at(holder, 0.0002)));
  }
  const Eigen::Vector3d bolt(-0.05, -0.24, 0.0);
  for (int i = 0; i < 300; ++i) {
    TrackState s = track.at(bolt, 0.0002);
    s.fastening = true; // vibration: the window never completes
    EXPECT_FALSE(teacher.update(s));
  }
  for (int i = 0; i < 300; ++i) {
    TrackState s = track.at(bolt, 0.0002);
    s.valid = false;
    EXPECT_FALSE(teacher.update(s));
  }
  // A slow drift of 10 mm/s leaves every window (2 mm from its mean) within 0.4 s.
  for (int i = 0; i < 300; ++i) {
    EXPECT_FALSE(teacher.update(track.at(bolt + Eigen::Vector3d(0.0001 * i, 0, 0))));
  }
  EXPECT_THROW(BoltTeacher(TeachParams{0.3}), std::invalid_argument);
}

// A tracker whose tilt is 0.6° off (what an uncalibrated accelerometer's bias and
// misalignment give it): with the holder's rest measuring the accelerometer's offset,
// the hold's tilt comes from the mean specific force, and the tip and axis are right.
TEST(BoltTeacher, TakesTheHoldsTiltFromTheAccelerometerWithTheHoldersOffset) {
  const double g = 9.8036;
  const Eigen::Vector3d holder_tip(0.25, -0.30, 0.10);
  const Eigen::Quaterniond holder(Eigen::AngleAxisd(30.0 * kDegToRad, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d offset(0.04, -0.06, 0.03); // m/s², in the tool frame
  const Eigen::Vector3d lever(0.160, 0.0, -0.040); // tracked point -> tip, tool frame
  TeachParams params;
  params.gravity = g;
  BoltTeacher teacher(params, holder_tip);
  Track track;
  const auto force = [&](const Eigen::Quaterniond& truth) {
    return Eigen::Vector3d(truth.conjugate() * Eigen::Vector3d(0, 0, g) + offset);
  };
  EXPECT_FALSE(teacher.accel_offset());
  for (int i = 0; i < 150; ++i) { // 1.5 s seated; the tracker knows the holder's pose
    TrackState s = track.at(holder_tip);
    s.valid = false; // not yet: the tracker starts in the holder
    s.in_holder = true;
    s.stationary = true;
    s.orientation = to_quat(holder);
    EXPECT_FALSE(teacher.update(s, force(holder)));
  }
  ASSERT_TRUE(teacher.accel_offset());
  EXPECT_LT((*teacher.accel_offset() - offset).norm(), 1e-9);

  const Eigen::Vector3d bolt(-0.40, -0.34, 0.0);
  const Eigen::Quaterniond truth(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond tracked = Eigen::Quaterniond(Eigen::AngleAxisd(
                                         0.6 * kDegToRad, Eigen::Vector3d(1, 1, 0).normalized())) *
                                     truth;
  const Eigen::Vector3d point = bolt - truth * lever; // the tracked point, right
  std::optional<TaughtBolt> got;
  for (int i = 0; i < 200 && !got; ++i) {
    TrackState s;
    s.t = (track.t += kStep);
    s.valid = true;
    s.stationary = true;
    s.orientation = to_quat(tracked);
    s.position = point;
    s.tip = point + tracked * lever; // 0.9 mm off
    s.tool_axis = tracked * Eigen::Vector3d::UnitZ();
    got = teacher.update(s, force(truth));
  }
  ASSERT_TRUE(got);
  EXPECT_TRUE(got->tilt_from_accelerometer);
  EXPECT_NEAR(got->tilt_correction_deg, 0.6, 1e-6);
  EXPECT_LT((got->position - bolt).norm(), 1e-6);
  EXPECT_LT((got->axis - Eigen::Vector3d::UnitZ()).norm(), 1e-9);

  // Without the specific force the tracker's orientation stands, as before.
  BoltTeacher plain(params, holder_tip);
  std::optional<TaughtBolt> old;
  for (int i = 0; i < 200 && !old; ++i) {
    TrackState s;
    s.t = (track.t += kStep);
    s.valid = true;
    s.orientation = to_quat(tracked);
    s.position = point;
    s.tip = point + tracked * lever;
    s.tool_axis = tracked * Eigen::Vector3d::UnitZ();
    old = plain.update(s);
  }
  ASSERT_TRUE(old);
  EXPECT_FALSE(old->tilt_from_accelerometer);
  EXPECT_GT((old->position - bolt).norm(), 0.8e-3);
}

// The tracker's heading 1° off after the holder (what the gyro's scale error leaves
// over a few turns), the balancer right: the move between two bolts measures the error
// and the second hold is turned onto the balancer's heading. The first bolt, reached
// from the holder, is not measured (bolt_teacher.hpp).
struct HeadingSession {
  double g = 9.8036;
  Eigen::Vector3d holder_tip{0.25, -0.30, 0.10};
  Eigen::Vector3d lever{0.160, 0.0, -0.040}; // tracked point -> tip, tool frame
  Eigen::Quaterniond truth{Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())};
  Eigen::Quaterniond tracked{Eigen::AngleAxisd(-1.0 * kDegToRad, Eigen::Vector3d::UnitZ()) * truth};
  Track track;
  bool balancer = true; ///< the balancer's readings reach the teacher

  Eigen::Vector3d force(const Eigen::Quaterniond& q, const Eigen::Vector3d& acceleration) const {
    return q.conjugate() * (acceleration + Eigen::Vector3d(0, 0, g));
  }
  void seat(BoltTeacher& teacher) {
    const Eigen::Quaterniond holder(Eigen::AngleAxisd(30.0 * kDegToRad, Eigen::Vector3d::UnitY()));
    for (int i = 0; i < 150; ++i) {
      TrackState s = track.at(holder_tip);
      s.in_holder = true;
      s.stationary = true;
      s.orientation = to_quat(holder);
      if (balancer) {
        teacher.balancer(holder_tip - holder * lever, s.t);
      }
      teacher.update(s, force(holder, Eigen::Vector3d::Zero()));
    }
  }
  /// The tip moves from `from` to `to` over 2 s (minimum jerk, rest to rest) and holds
  /// there; the tracked point is right, the orientation the tracker's.
  std::optional<TaughtBolt> visit(BoltTeacher& teacher, const Eigen::Vector3d& from,
                                  const Eigen::Vector3d& to) {
    const double duration = 2.0;
    for (int i = 0; i < 400; ++i) {
      const double t = 0.01 * i;
      const double x = std::min(t / duration, 1.0);
      const double shape = x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
      const double accel =
          t < duration ? x * (60.0 - 180.0 * x + 120.0 * x * x) / (duration * duration) : 0.0;
      const Eigen::Vector3d tip = from + shape * (to - from);
      const Eigen::Vector3d point = tip - truth * lever;
      TrackState s;
      s.t = (track.t += kStep);
      s.valid = true;
      s.stationary = t >= duration;
      s.orientation = to_quat(tracked);
      s.position = point;
      s.tip = point + tracked * lever;
      s.tool_axis = tracked * Eigen::Vector3d::UnitZ();
      if (balancer) {
        teacher.balancer(point, s.t);
      }
      if (auto got = teacher.update(s, force(truth, accel * (to - from)))) {
        return got;
      }
    }
    return std::nullopt;
  }
};

TEST(BoltTeacher, TurnsTheHoldOntoTheBalancersHeadingMeasuredOverTheMoveBetweenBolts) {
  HeadingSession session;
  TeachParams params;
  params.gravity = session.g;
  // A move measuring to 0.01°, so that this one move decides (the defaults combine several).
  params.move_heading_sigma_deg = 0.01;
  BoltTeacher teacher(params, session.holder_tip);
  session.seat(teacher);
  const Eigen::Vector3d a(-0.40, -0.34, 0.0);
  const Eigen::Vector3d b(-0.05, -0.50, 0.0);
  const auto first = session.visit(teacher, session.holder_tip, a);
  ASSERT_TRUE(first);
  EXPECT_FALSE(first->heading_from_balancer);      // from the holder: not measured
  EXPECT_GT((first->position - a).norm(), 2.5e-3); // 1° at 0.16 m
  const auto second = session.visit(teacher, a, b);
  ASSERT_TRUE(second);
  EXPECT_TRUE(second->heading_from_balancer);
  EXPECT_NEAR(second->heading_correction_deg, 1.0, 0.02);
  // What is left is the still window's own: it opens while the tip settles its last 2 mm.
  EXPECT_LT((second->position - b).norm(), 1.2e-3);
}

TEST(BoltTeacher, WithoutBalancerReadingsTheTrackersHeadingStands) {
  HeadingSession session;
  session.balancer = false;
  TeachParams params;
  params.gravity = session.g;
  params.move_heading_sigma_deg = 0.01;
  BoltTeacher teacher(params, session.holder_tip);
  session.seat(teacher);
  const Eigen::Vector3d a(-0.40, -0.34, 0.0);
  const Eigen::Vector3d b(-0.05, -0.50, 0.0);
  ASSERT_TRUE(session.visit(teacher, session.holder_tip, a));
  const auto second = session.visit(teacher, a, b);
  ASSERT_TRUE(second);
  EXPECT_FALSE(second->heading_from_balancer);
  EXPECT_GT((second->position - b).norm(), 2.5e-3);
}

TEST(TaughtStation, BoltsAndSequenceInTeachOrderKeepingTorqueAndPset) {
  config::Station st;
  st.name = "s";
  config::Bolt b1;
  b1.id = "B1";
  b1.torque_nm = 25.0;
  b1.pset = 3;
  config::Bolt b2 = b1;
  b2.id = "B2";
  b2.pset = 4;
  st.bolts = {b1, b2};
  st.sequence = {"B1", "B2"};
  TaughtBolt t;
  t.position = {0.1, 0.2, 0.0};
  t.axis = {0.0, 0.0, 2.0};
  config::Bolt defaults;
  defaults.torque_nm = 10.0;
  const auto out = taught_station(st, {{"B2", t}, {"N1", t}, {"B1", t}}, defaults);
  EXPECT_EQ(out.sequence, (std::vector<std::string>{"B2", "N1", "B1"}));
  ASSERT_EQ(out.bolts.size(), 3u);
  EXPECT_EQ(out.bolts[0].pset, 4);
  EXPECT_EQ(out.bolts[1].torque_nm, 10.0);
  EXPECT_EQ(out.bolts[2].position, (config::Vec3{0.1, 0.2, 0.0}));
  EXPECT_EQ(out.bolts[2].axis, (config::Vec3{0.0, 0.0, 1.0}));
  EXPECT_THROW(taught_station(st, {{"B1", t}, {"B1", t}}, defaults), std::invalid_argument);
  const auto re = reteach(st, {{"B2", t}});
  EXPECT_EQ(re.sequence, st.sequence);
  EXPECT_EQ(re.bolts[0], st.bolts[0]);
  EXPECT_EQ(re.bolts[1].position, (config::Vec3{0.1, 0.2, 0.0}));
  EXPECT_THROW(reteach(st, {{"B9", t}}), std::invalid_argument);
}

} // namespace
} // namespace fastrack::teach
