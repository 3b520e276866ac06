// Bolt identification in the KF-PF (§3, §4): the gate, the per-particle
// choice, the multi-hypothesis split over close candidates and its deferred
// resolution, and the orientation correction at a bolt.
#include <fastrack/core/units.hpp>
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/kfpf/bolt_identification.hpp>
#include <fastrack/fusion/trackers/kfpf/tracker_kfpf.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <utility>

namespace fastrack::fusion {
namespace {

const Eigen::Vector3d kTip(0.165, 0.0, 0.0);

Eigen::Quaterniond yaw(double a) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
}

/// Rest at P1 with a rundown, a 3 s move to P2 while turning, rest, a rundown.
struct TwoBoltTask {
  Eigen::Vector3d p1{0.0, 0.0, 0.8};
  Eigen::Vector3d p2{0.45, 0.25, 0.85};
  double yaw1 = 0.3;
  double yaw2 = 0.6;
  double move_start = 3.0;
  double move_end = 6.0;
  double gravity = 9.81;

  double s(double t) const {
    const double x = std::clamp((t - move_start) / (move_end - move_start), 0.0, 1.0);
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x)); // C² ramp
  }
  Eigen::Vector3d position(double t) const { return p1 + s(t) * (p2 - p1); }
  Eigen::Quaterniond orientation(double t) const { return yaw(yaw1 + s(t) * (yaw2 - yaw1)); }
  Eigen::Vector3d bolt1() const { return p1 + orientation(0.0) * kTip; }
  Eigen::Vector3d bolt4() const { return p2 + orientation(move_end) * kTip; }
  bool rundown(double t) const { return (t > 2.0 && t < 2.4) || (t > 6.6 && t < 7.0); }
};

StationModel two_bolt_station(const TwoBoltTask& task, double second_angle) {
  StationModel st;
  st.gravity = task.gravity;
  st.tip_offset = kTip;
  st.position_max_error = 0.007;
  auto bolt = [&](const char* id, const Eigen::Vector3d& p) {
    BoltModel b;
    b.id = id;
    b.position = p;
    b.axis = {0, 0, 1};
    st.bolts.push_back(b);
  };
  bolt("B1", task.bolt1());
  // Also on the circle the gate allows around P1, `second_angle` away from B1.
  bolt("B2", task.p1 + yaw(task.yaw1 + second_angle) * kTip);
  bolt("B3", {1.5, -1.0, 0.8});
  bolt("B4", task.bolt4());
  return st;
}

void run_task(KfPf& tracker, const TwoBoltTask& task, std::vector<BoltEvent>& events) {
  std::mt19937 rng(4);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double dt = 1.0 / 200.0;
  double next_position = 0.01;
  for (int k = 1; k * dt <= 8.0; ++k) {
    const double t = k * dt;
    while (next_position <= t + 1e-12) {
      PositionSample p;
      p.t = from_seconds(next_position);
      p.p = task.position(next_position) + 0.0005 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
      tracker.update_position(p);
      next_position += 0.01;
    }
    const double h = 1e-3;
    const Eigen::Vector3d acc =
        (task.position(t + h) - 2.0 * task.position(t) + task.position(t - h)) / (h * h);
    const Eigen::Quaterniond q = task.orientation(t);
    ImuSample s;
    s.t = from_seconds(t);
    s.accel = q.conjugate() * (acc + Eigen::Vector3d(0, 0, task.gravity)) +
              0.02 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    if (task.rundown(t)) {
      // The rundown's vibration: 50 Hz along the bit, peaks above 20 m/s² (Rules 5-4..5-7).
      s.accel[2] += 15.0 * std::sin(2.0 * std::numbers::pi * 50.0 * t + 0.3);
    }
    const Eigen::Quaterniond d =
        task.orientation(t - 0.5 * dt - 1e-5).conjugate() * task.orientation(t - 0.5 * dt + 1e-5);
    const Eigen::AngleAxisd aa(d);
    s.gyro = aa.axis() * aa.angle() / 2e-5 + 0.001 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    tracker.update_imu(s);
    tracker.take_events(events);
  }
}

TEST(BoltGate, CandidatesAreTheBoltsAtTipDistanceFromTheTrackedPoint) {
  const TwoBoltTask task;
  const StationModel st = two_bolt_station(task, 14.0 * kRadPerDeg);
  EXPECT_NEAR(position_sensor_error(task.p1, st.bolts[0].position, kTip), 0.0, 1e-12);
  std::vector<BoltIndex> candidates;
  gate_candidates(task.p1 + Eigen::Vector3d(0.003, 0, 0), st, 0.009, candidates);
  EXPECT_EQ(candidates, (std::vector<BoltIndex>{0, 1}));
  gate_candidates(task.p2, st, 0.009, candidates);
  EXPECT_EQ(candidates, (std::vector<BoltIndex>{3}));
}

TEST(KfPfBolts, SplitsOverCloseCandidatesAndResolvesAtTheNextBolt) {
  const TwoBoltTask task;
  // B1 and B2 are 41 mm apart (the thesis' 40 mm) and both pass the gate at P1.
  const StationModel st = two_bolt_station(task, 14.3 * kRadPerDeg);
  ASSERT_NEAR((st.bolts[0].position - st.bolts[1].position).norm(), 0.041, 0.001);
  KfPf tracker(st, kfpf_params_for(20), 9);
  TrackerInit init;
  init.mode = InitMode::Unknown; // heading unknown: the particles disagree at B1
  tracker.reset(init);
  std::vector<BoltEvent> events;
  run_task(tracker, task, events);

  ASSERT_GE(events.size(), 2U);
  const BoltEvent& first = events.front();
  EXPECT_EQ(first.fastening_index, 0);
  EXPECT_TRUE(first.provisional);
  EXPECT_EQ(first.candidates.size(), 2U);
  const BoltEvent& second = events.back();
  EXPECT_EQ(second.fastening_index, 1);
  EXPECT_EQ(second.bolt, 3);
  EXPECT_FALSE(second.provisional);
  // Deferred resolution: B1 was right; if B2 was output first, a revision says so.
  if (first.bolt != 0) {
    bool revised = false;
    for (const auto& e : events) {
      revised = revised || (e.revision && e.fastening_index == 0 && e.bolt == 0);
    }
    EXPECT_TRUE(revised);
  }
  EXPECT_EQ(tracker.identified_sequence(), (std::vector<BoltIndex>{0, 3}));
  // After the resolution every particle is back in one pool, at the true pose.
  EXPECT_EQ(tracker.filter_state().hypotheses.size(), 1U);
  EXPECT_LT(to_eigen(tracker.state().orientation).angularDistance(task.orientation(8.0)),
            1.0 * kRadPerDeg);
  ASSERT_EQ(tracker.state().hypotheses.size(), 1U);
  EXPECT_EQ(tracker.state().hypotheses[0].sequence, (std::vector<BoltIndex>{0, 3}));
}

/// A cloud of `n` particles at the point `p`, spread evenly in heading from `first`.
KfPfState heading_grid(std::size_t n, const Eigen::Vector3d& p, double first) {
  KfPfState st;
  st.particles.resize(n);
  st.scratch.resize(n);
  const auto count = static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    st.particles.place(i, yaw(first + 2.0 * std::numbers::pi * static_cast<double>(i) / count),
                       1.0 / count);
    for (Eigen::Index c = 0; c < 3; ++c) {
      st.particles.p[static_cast<std::size_t>(c)][i] = p[c];
    }
  }
  st.particles.restart_calculated_tracks();
  st.hypotheses.assign(1, SequenceHypothesis{});
  st.have_position = true;
  st.last_position = p;
  return st;
}

TEST(KfPfBolts, ACloudStillSpreadInHeadingKeepsTheBoltBetweenTwoOfItsParticles) {
  // A 240 mm reach: 20 particles 18° apart put their tips 75 mm apart on the circle, so
  // the bolt the tool is at (B1, heading 0) lies 37.7 mm from its two nearest particles,
  // beyond the 35 mm PEP limit, while a particle sits on B2, 27° round the circle.
  const Eigen::Vector3d p(0.0, 0.0, 0.8);
  const Eigen::Vector3d reach(0.24, 0.0, 0.0);
  StationModel station;
  station.tip_offset = reach;
  station.position_max_error = 0.007;
  for (const auto& [id, heading] : {std::pair{"B1", 0.0}, std::pair{"B2", 27.0}}) {
    BoltModel b;
    b.id = id;
    b.position = p + yaw(heading * kRadPerDeg) * reach;
    b.axis = {0, 0, 1};
    station.bolts.push_back(b);
  }
  const KfPfParams params = kfpf_params_for(20);
  ASSERT_DOUBLE_EQ(params.pep_limit_m, 0.035);
  {
    // The cloud has not chosen (an unknown start's first window): both bolts stay open.
    KfPfState st = heading_grid(20, p, 9.0 * kRadPerDeg);
    std::vector<BoltEvent> events;
    identify_fastened_bolt(st, station, params, from_seconds(1.0), events);
    ASSERT_EQ(events.size(), 1U);
    EXPECT_TRUE(events[0].provisional);
    EXPECT_EQ(events[0].candidates, (std::vector<BoltIndex>{0, 1}));
    EXPECT_EQ(st.hypotheses.size(), 2U);
  }
  {
    // The same cloud once it claims to know its orientation: the thesis' limit, B2 alone.
    KfPfState st = heading_grid(20, p, 9.0 * kRadPerDeg);
    st.orientation_known = true;
    std::vector<BoltEvent> events;
    identify_fastened_bolt(st, station, params, from_seconds(1.0), events);
    ASSERT_EQ(events.size(), 1U);
    EXPECT_FALSE(events[0].provisional);
    EXPECT_EQ(events[0].bolt, 1);
  }
}

TEST(KfPfBolts, TheBoltIsChosenAtTheBalancersPointNotWhereTheVibrationSwungTheParticles) {
  // The tool held still on B1 while the rundown's onset was being confirmed: the
  // particles integrated ~0.2 s of a pneumatic tool's vibration and their positions
  // swung 90 mm down and 45 mm aside, their orientations still right (tilted faces,
  // pneumatic seed 157 without tool.log: every particle 96 mm from C2 and farther from T3,
  // the tool on T3, and C2 was taken). The balancer reads where the tool is.
  const Eigen::Vector3d p(0.0, 0.0, 0.8);
  StationModel station;
  station.tip_offset = kTip;
  station.position_max_error = 0.007;
  // B2 as far from the point as the tip (the gate keeps it), 26 mm from the swung tips.
  const Eigen::Vector3d swung_tip(0.12, 0.0, 0.71);
  const Eigen::Vector3d b2 = p + kTip.norm() * (Eigen::Vector3d(0.12, -0.02, -0.09)).normalized();
  for (const auto& [id, where] :
       {std::pair{"B1", Eigen::Vector3d(p + kTip)}, std::pair{"B2", b2}}) {
    BoltModel b;
    b.id = id;
    b.position = where;
    b.axis = {0, 0, 1};
    station.bolts.push_back(b);
  }
  ASSERT_LT((swung_tip - b2).norm(), 0.03);
  const KfPfParams params = kfpf_params_for(20);
  KfPfState st = heading_grid(20, p, 0.0);
  for (std::size_t i = 0; i < st.particles.size(); ++i) {
    st.particles.set_orientation(i, yaw(0.0)); // the cloud knows its orientation
    st.particles.p[0][i] = p.x() - 0.045;
    st.particles.p[2][i] = p.z() - 0.09;
  }
  st.orientation_known = true;
  std::vector<BoltEvent> events;
  identify_fastened_bolt(st, station, params, from_seconds(1.0), events);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_FALSE(events[0].provisional);
  EXPECT_EQ(events[0].bolt, 0);
}

TEST(KfPfBolts, OneCandidateFixesTheHeading) {
  const TwoBoltTask task;
  // B2 far round the circle: outside every particle's PEP limit, and not the nearest.
  StationModel st = two_bolt_station(task, 120.0 * kRadPerDeg);
  KfPf tracker(st, kfpf_params_for(20), 2);
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation = yaw(task.yaw1 + 6.0 * kRadPerDeg); // a 6° heading error to start with
  tracker.reset(init);
  std::vector<BoltEvent> events;
  run_task(tracker, task, events);
  ASSERT_EQ(events.size(), 2U);
  EXPECT_EQ(events[0].bolt, 0);
  EXPECT_FALSE(events[0].provisional);
  EXPECT_EQ(events[1].bolt, 3);
  EXPECT_EQ(tracker.identified_sequence(), (std::vector<BoltIndex>{0, 3}));
  // §4: at the bolt the orientation is set from the geometry, the 6° are gone.
  EXPECT_LT(to_eigen(tracker.state().orientation).angularDistance(task.orientation(8.0)),
            1.0 * kRadPerDeg);
  EXPECT_LT((tracker.state().tip - task.bolt4()).norm(), 0.005);
}

} // namespace
} // namespace fastrack::fusion
