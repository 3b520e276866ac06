// The KF-PF on synthetic motion: it converges from a known and from an unknown
// start, is deterministic per seed, and the EKF baseline tracks the same data.
#include "synthetic_motion.hpp"

#include <fastrack/core/units.hpp>
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/tracker.hpp>
#include <fastrack/fusion/trackers/kfpf/tracker_kfpf.hpp>
#include <fastrack/fusion/trackers/tracker_ekf.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fastrack::fusion {
namespace {

StationModel synthetic_station(const test::SyntheticMotion& m) {
  StationModel s;
  s.gravity = m.gravity;
  s.tip_offset = {0.165, 0.0, -0.04};
  s.imu_rate_hz = m.imu_rate_hz;
  return s;
}

struct RunResult {
  double rmse_deg = 0.0; ///< after `from_s`
  double max_deg = 0.0;
  double tip_rmse_mm = 0.0;
};

RunResult run(Tracker& tracker, const test::SyntheticMotion& m, const test::SampleStream& samples,
              double from_s) {
  std::size_t j = 0;
  double sum = 0.0;
  double tip = 0.0;
  long n = 0;
  RunResult r;
  for (const auto& s : samples.imu) {
    while (j < samples.positions.size() && samples.positions[j].t <= s.t) {
      tracker.update_position(samples.positions[j++]);
    }
    tracker.update_imu(s);
    const double t = seconds(s.t);
    if (t < from_s) {
      continue;
    }
    const double e =
        orientation_error(to_eigen(tracker.state().orientation), m.orientation(t)).total;
    const Eigen::Vector3d true_tip =
        m.position(t) + m.orientation(t) * Eigen::Vector3d(0.165, 0, -0.04);
    sum += e * e;
    tip += (to_eigen(tracker.state().tip) - true_tip).squaredNorm();
    r.max_deg = std::max(r.max_deg, e * kDegPerRad);
    ++n;
  }
  r.rmse_deg = kDegPerRad * std::sqrt(sum / static_cast<double>(n));
  r.tip_rmse_mm = 1e3 * std::sqrt(tip / static_cast<double>(n));
  return r;
}

TrackerInit known_start(const test::SyntheticMotion& m) {
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation = m.orientation(0.0);
  init.position = m.position(0.0);
  return init;
}

TEST(KfPf, KnownStartTracksOrientationAndTip) {
  const test::SyntheticMotion m;
  const auto samples = test::make_samples(m, 30.0);
  KfPf tracker(synthetic_station(m), kfpf_params_for(20), 3);
  tracker.reset(known_start(m));
  // Scored from 0.1 s: before the first balancer position there is no tip.
  const RunResult r = run(tracker, m, samples, 0.1);
  EXPECT_LT(r.rmse_deg, 1.0);
  EXPECT_LT(r.max_deg, 3.0);
  EXPECT_LT(r.tip_rmse_mm, 5.0);
  EXPECT_TRUE(tracker.state().valid);
}

TEST(KfPf, UnknownStartFindsTheHeading) {
  test::SyntheticMotion m;
  m.yaw0 = 2.4; // far from any particular particle's start
  const auto samples = test::make_samples(m, 40.0);
  KfPf tracker(synthetic_station(m), kfpf_params_for(20), 5);
  TrackerInit init;
  init.mode = InitMode::Unknown;
  tracker.reset(init);
  // Tilt comes from the rest, heading from the motion: judged after 15 s of motion.
  const RunResult r = run(tracker, m, samples, m.rest_s + 15.0);
  EXPECT_LT(r.rmse_deg, 3.0);
  EXPECT_TRUE(tracker.state().valid);
}

TEST(KfPf, SameSeedSameTrackOtherSeedAnotherOne) {
  const test::SyntheticMotion m;
  const auto samples = test::make_samples(m, 6.0);
  KfPf a(synthetic_station(m), kfpf_params_for(20), 11);
  KfPf b(synthetic_station(m), kfpf_params_for(20), 11);
  KfPf c(synthetic_station(m), kfpf_params_for(20), 12);
  for (Tracker* t :
       {static_cast<Tracker*>(&a), static_cast<Tracker*>(&b), static_cast<Tracker*>(&c)}) {
    t->reset(known_start(m));
    run(*t, m, samples, 0.0);
  }
  EXPECT_EQ(to_eigen(a.state().orientation).coeffs(), to_eigen(b.state().orientation).coeffs());
  EXPECT_EQ(a.state().tip, b.state().tip);
  EXPECT_NE(to_eigen(a.state().orientation).coeffs(), to_eigen(c.state().orientation).coeffs());
  // A reset starts the same run again.
  a.reset(known_start(m));
  run(a, m, samples, 0.0);
  EXPECT_EQ(to_eigen(a.state().orientation).coeffs(), to_eigen(b.state().orientation).coeffs());
}

TEST(KfPf, HoldsStillWhileStationary) {
  test::SyntheticMotion m;
  m.rest_s = 1000.0; // never moves
  const auto samples = test::make_samples(m, 8.0);
  KfPf tracker(synthetic_station(m), kfpf_params_for(20), 1);
  tracker.reset(known_start(m));
  run(tracker, m, samples, 0.0);
  EXPECT_TRUE(tracker.state().stationary);
  // Rule 6-4: ω = 0 and no resampling, so the orientation stays at the start.
  EXPECT_LT(to_eigen(tracker.state().orientation).angularDistance(m.orientation(0.0)) * kDegPerRad,
            0.5);
}

TEST(KfPf, RejectsImpossibleSettings) {
  KfPfParams p = kfpf_params_for(20);
  p.particles = 0;
  EXPECT_THROW(KfPf(StationModel{}, p), std::invalid_argument);
  TrackerInit holder;
  holder.mode = InitMode::Holder;
  KfPf tracker(StationModel{}, kfpf_params_for(20));
  EXPECT_THROW(tracker.reset(holder), std::invalid_argument); // no holder in the station
}

TEST(KfPf, FactoryKnowsItsTrackersAndNamesUnknownOnes) {
  const StationModel station;
  EXPECT_EQ(make_tracker("kfpf", station, {})->name(), "kfpf");
  EXPECT_EQ(make_tracker("ekf", station, {})->name(), "ekf");
  try {
    make_tracker("nonesuch", station, {});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nonesuch"), std::string::npos);
  }
}

TEST(Ekf, KnownStartTracksTheSameMotion) {
  const test::SyntheticMotion m;
  const auto samples = test::make_samples(m, 30.0);
  Ekf tracker(synthetic_station(m), EkfParams{});
  tracker.reset(known_start(m));
  // Scored from 0.1 s: before the first balancer position there is no tip.
  const RunResult r = run(tracker, m, samples, 0.1);
  EXPECT_LT(r.rmse_deg, 2.0);
  EXPECT_LT(r.tip_rmse_mm, 8.0);
}

} // namespace
} // namespace fastrack::fusion
