// The KF-PF's converged mode and its guards (issue 10): the error-state refiner
// alone (a knock does not turn the heading; its noise is measured from the samples),
// the KF-PF's re-spread when the measurements contradict the cloud, the unobserved
// heading, and set_state() restoring the refiner with the rest of the filter.
#include "kfpf_fixture.hpp"

#include <fastrack/core/units.hpp>
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_refiner.hpp>
#include <fastrack/fusion/trackers/kfpf/tracker_kfpf.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fastrack::fusion {
namespace {

constexpr double kG = 9.81;

double heading_error_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return orientation_error(a, b).heading * kDegPerRad;
}

TEST(ErrorStateRefiner, KnockOnARestingToolLeavesTheHeadingAndRaisesTheMeasuredNoise) {
  const ErrorStateRefiner refiner;
  RefinerState s;
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d p0(0.2, -0.1, 1.0);
  refiner.seed(s, q0, 1e-4 * Eigen::Matrix3d::Identity(), p0, Eigen::Vector3d::Zero(),
               Eigen::Vector3d::Zero(), false);
  const double dt = 1.0 / 285.0;
  const Eigen::Vector3d at_rest = q0.conjugate() * Eigen::Vector3d(0.0, 0.0, kG);
  for (int k = 0; k < 2 * 285; ++k) {
    // A 4 g knock ringing at ~140 Hz for 30 ms (alternating sign: no net impulse),
    // half a second in; the balancer sees the tool where it was.
    const double t = k * dt;
    Eigen::Vector3d force = at_rest;
    if (t > 0.5 && t < 0.53) {
      force += ((k % 2) != 0 ? 1.0 : -1.0) * Eigen::Vector3d(4.0 * kG, -2.0 * kG, 3.0 * kG);
    }
    refiner.predict(s, Eigen::Vector3d::Zero(), force, kG, dt, false, true);
    if (k == static_cast<int>(0.54 / dt)) {
      EXPECT_GT(s.force_variance, 10.0); // m²/s⁴: the knock is in the measured noise
    }
    if (k % 3 == 0) {
      refiner.update_position(s, p0);
    }
  }
  EXPECT_LT(heading_error_deg(s.q, q0), 0.2);
  EXPECT_LT(s.q.angularDistance(q0) * kDegPerRad, 0.3);
  EXPECT_LT((s.p - p0).norm(), 0.003);
}

/// Heading error (deg) after 1.5 s of a motor running on a tool the balancer sees still:
/// a tone that the 100 Hz samples alias to 4.5 Hz, 10 m/s² across the spindle.
double heading_after_aliased_tone(double slow_force_tau_s, double innovation_time_s) {
  RefinerParams params;
  params.slow_force_tau_s = slow_force_tau_s;
  params.innovation_time_s = innovation_time_s;
  const ErrorStateRefiner refiner(params);
  RefinerState s;
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d p0(0.2, -0.1, 1.0);
  refiner.seed(s, q0, 1e-4 * Eigen::Matrix3d::Identity(), p0, Eigen::Vector3d::Zero(),
               Eigen::Vector3d::Zero(), false);
  const double dt = 0.01;
  const Eigen::Vector3d at_rest = q0.conjugate() * Eigen::Vector3d(0.0, 0.0, kG);
  double worst = 0.0;
  for (int k = 0; k < 150; ++k) {
    const double t = k * dt;
    const double w = 2.0 * std::numbers::pi * 195.5 * t; // 195.5 Hz: 4.5 Hz at 100 Hz
    const Eigen::Vector3d force = at_rest + 10.0 * Eigen::Vector3d(std::sin(w), std::cos(w), 0.0);
    refiner.predict(s, Eigen::Vector3d::Zero(), force, kG, dt, false, true);
    refiner.update_position(s, p0);
    worst = std::max(worst, std::abs(heading_error_deg(s.q, q0)));
  }
  return worst;
}

TEST(ErrorStateRefiner, AMotorToneAliasedToAFewHertzCountsAsNoiseWithTheSlowForceVariance) {
  // Sample to sample the 4.5 Hz alias changes by a quarter of its amplitude only, so the
  // samples' own consistency takes it for motion and the heading turns to explain why
  // the balancer does not move; the variance about the force's 0.1 s low-pass sees it.
  const double white_only = heading_after_aliased_tone(0.0, 0.0);
  const double with_slow = heading_after_aliased_tone(0.1, 0.0);
  EXPECT_GT(white_only, 1.5); // the turn the option is for (3.1° when written)
  EXPECT_LT(with_slow, 0.5 * white_only) << white_only << "° against " << with_slow << "°";
}

TEST(ErrorStateRefiner, InnovationsLargerThanPredictedDoNotTurnTheHeading) {
  // The same tone with the default parameters: the balancer's innovations are several
  // times what the filter predicts, and the attitude is corrected against their observed
  // size, so the heading stays where it was (without it: 3.1°).
  const double off = heading_after_aliased_tone(0.0, 0.0);
  const double adaptive = heading_after_aliased_tone(0.0, RefinerParams{}.innovation_time_s);
  EXPECT_GT(off, 1.5);
  EXPECT_LT(adaptive, 0.5) << "against " << off << "° without";
}

TEST(ErrorStateRefiner, TheCloudFarOffIsBeyondTheFallbackGate) {
  const ErrorStateRefiner refiner;
  RefinerState s;
  refiner.seed(s, Eigen::Quaterniond::Identity(), 1e-4 * Eigen::Matrix3d::Identity(),
               Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), false);
  const Eigen::Matrix3d cloud = 1e-4 * Eigen::Matrix3d::Identity();
  const double gate = refiner.params().fallback_sigmas;
  const Eigen::Quaterniond near(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond far(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(refiner.distance2(s, near, cloud), gate * gate);
  EXPECT_GT(refiner.distance2(s, far, cloud), gate * gate);
}

TEST(KfPfRefiner, KnownStartEngagesTheRefinerAndTracks) {
  const test::SyntheticMotion m;
  const auto samples = test::make_samples(m, 20.0);
  KfPf tracker(test::station_for(m), kfpf_params_for(20), 3);
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation = m.orientation(0.0);
  init.position = m.position(0.0);
  tracker.reset(init);
  test::feed(tracker, samples, 20.0);
  EXPECT_TRUE(tracker.filter_state().refiner.engaged);
  EXPECT_EQ(to_eigen(tracker.state().orientation).coeffs(),
            tracker.filter_state().refiner.q.coeffs());
  EXPECT_LT(to_eigen(tracker.state().orientation).angularDistance(m.orientation(20.0)) * kDegPerRad,
            1.0);
}

TEST(KfPfRefiner, ContradictedCloudIsRespreadAndFindsTheHeading) {
  // The filter is told a heading 120° off: the balancer's track contradicts every
  // particle, the cloud is re-spread about its tilt and chooses the heading again.
  test::SyntheticMotion m;
  const auto samples = test::make_samples(m, 40.0);
  KfPf tracker(test::station_for(m), kfpf_params_for(20), 9);
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation = Eigen::AngleAxisd(2.1, Eigen::Vector3d::UnitZ()) * m.orientation(0.0);
  init.position = m.position(0.0);
  tracker.reset(init);
  test::feed(tracker, samples, 40.0);
  EXPECT_GE(tracker.filter_state().respreads, 1);
  EXPECT_LT(heading_error_deg(to_eigen(tracker.state().orientation), m.orientation(40.0)), 3.0);
  EXPECT_TRUE(tracker.state().valid);
}

TEST(KfPfRefiner, TurningWithoutTranslationLeavesTheHeadingUnobserved) {
  test::SyntheticMotion m;
  m.translation = 0.0; // rotation about the tracked point only
  const auto samples = test::make_samples(m, 40.0);
  KfPfParams params = kfpf_params_for(20);
  params.heading_unobserved_s = 20.0;
  KfPf tracker(test::station_for(m), params, 3);
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation = m.orientation(0.0);
  init.position = m.position(0.0);
  tracker.reset(init);
  test::feed(tracker, samples, m.rest_s + 15.0);
  EXPECT_TRUE(tracker.state().valid); // 15 s of turning: still within the bound
  test::feed(tracker, samples, 40.0, m.rest_s + 15.0);
  EXPECT_TRUE(tracker.filter_state().heading_unobserved);
  EXPECT_FALSE(tracker.state().valid);
}

TEST(KfPfRefiner, SetStateRestoresTheRefinerWithTheFilter) {
  const test::SyntheticMotion m;
  const auto samples = test::make_samples(m, 12.0);
  KfPf tracker(test::station_for(m), kfpf_params_for(20), 4);
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation = m.orientation(0.0);
  init.position = m.position(0.0);
  tracker.reset(init);
  test::feed(tracker, samples, 6.0);
  const KfPfState saved = tracker.filter_state();
  const Eigen::Quaterniond at_save = tracker.filter_state().refiner.q;
  test::feed(tracker, samples, 12.0, 6.0);
  EXPECT_FALSE(tracker.filter_state().refiner.q.isApprox(at_save));
  tracker.set_state(saved);
  EXPECT_TRUE(tracker.filter_state().refiner.q.isApprox(at_save));
  EXPECT_TRUE(tracker.filter_state().refiner.cov.isApprox(saved.refiner.cov));
}

TEST(KfPfState, SetStateMakesAnotherTrackerContinueExactlyAsTheFirst) {
  // The state is complete: a tracker made with another seed and started otherwise
  // continues, from the first's state, sample for sample as the first does (the
  // random source, the init, the holder watch, the rundown arbiter and the pending
  // events are all in KfPfState).
  const test::SyntheticMotion m;
  const auto samples = test::make_samples(m, 12.0);
  KfPf first(test::station_for(m), kfpf_params_for(20), 4);
  first.reset(TrackerInit{}); // unknown start: the random source decides
  test::feed(first, samples, 6.0);
  const KfPfState saved = first.filter_state();
  KfPf second(test::station_for(m), kfpf_params_for(20), 99);
  TrackerInit other;
  other.mode = InitMode::Known;
  other.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitZ()));
  second.reset(other);
  test::feed(second, samples, 3.0);
  second.set_state(saved);
  test::feed(first, samples, 12.0, 6.0);
  test::feed(second, samples, 12.0, 6.0);
  EXPECT_EQ(to_eigen(first.state().orientation).coeffs(),
            to_eigen(second.state().orientation).coeffs());
  EXPECT_EQ(first.state().tip, second.state().tip);
  EXPECT_EQ(first.filter_state().respreads, second.filter_state().respreads);
  EXPECT_EQ(first.filter_state().init.mode, InitMode::Unknown);
  EXPECT_EQ(second.filter_state().init.mode, InitMode::Unknown);
}

} // namespace
} // namespace fastrack::fusion
