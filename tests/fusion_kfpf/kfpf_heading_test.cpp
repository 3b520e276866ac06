// The KF-PF's heading guards (issue 10): a wrong heading is found under vibration
// that hides it from the innovations, the effective sample size decides when a pool
// is resampled, and the magnetometer's heading with its disturbance rejection.
#include "kfpf_fixture.hpp"

#include <fastrack/core/units.hpp>
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/kfpf/magnetic_heading.hpp>
#include <fastrack/fusion/trackers/kfpf/tracker_kfpf.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fastrack::fusion {
namespace {

TEST(KfPfHeading, AWrongHeadingIsFoundUnderAVibrationThatHidesItFromTheInnovations) {
  // 3 m/s² of white vibration per sample (a phone on the IMU, BROAD 26): the
  // innovations' expectation grows with it, and the contradiction by innovations
  // alone never fires. The balancer's horizontal acceleration against the tracked
  // one does not depend on the noise.
  test::SyntheticMotion m;
  m.accel_noise = 3.0;
  const auto samples = test::make_samples(m, 40.0, 11);
  KfPf tracker(test::station_for(m), kfpf_params_for(20), 5);
  tracker.reset(test::known_start(m, 2.1)); // 120° off
  test::feed(tracker, samples, 40.0);
  EXPECT_GE(tracker.filter_state().respreads, 1);
  EXPECT_LT(
      std::abs(
          orientation_error(to_eigen(tracker.state().orientation), m.orientation(40.0)).heading) *
          kDegPerRad,
      3.0);
  EXPECT_TRUE(tracker.state().valid);
}

TEST(KfPfHeading, TheRightHeadingIsLeftAloneUnderTheSameVibration) {
  test::SyntheticMotion m;
  m.accel_noise = 3.0;
  const auto samples = test::make_samples(m, 40.0, 12);
  KfPf tracker(test::station_for(m), kfpf_params_for(20), 6);
  tracker.reset(test::known_start(m, 0.0));
  test::feed(tracker, samples, 40.0);
  // Never turned: no re-spread, and the heading within what 3 m/s² of vibration
  // costs the refiner itself (2.8° here; the check measures only until a known
  // start, the holder or a bolt has fixed the heading).
  EXPECT_EQ(tracker.filter_state().respreads, 0);
  EXPECT_LT(
      std::abs(
          orientation_error(to_eigen(tracker.state().orientation), m.orientation(40.0)).heading) *
          kDegPerRad,
      5.0);
}

TEST(KfPfHeading, PoolsAreResampledOnlyWhenTheirEffectiveSampleSizeFalls) {
  const test::SyntheticMotion m;
  const auto samples = test::make_samples(m, 30.0, 13);
  // Known start: the particles agree, their weights stay even, resampling is rare.
  KfPf known(test::station_for(m), kfpf_params_for(20), 7);
  known.reset(test::known_start(m, 0.0));
  test::feed(known, samples, 30.0);
  // Unknown start: the first windows tell the headings apart, and the pool is
  // resampled onto the right one.
  KfPf unknown(test::station_for(m), kfpf_params_for(20), 7);
  unknown.reset(TrackerInit{});
  test::feed(unknown, samples, 30.0);
  EXPECT_GE(unknown.filter_state().resamplings, 1);
  EXPECT_LT(known.filter_state().resamplings, unknown.filter_state().resamplings);
  // Always resampling (the thesis) is the fraction 1.
  KfPfParams always = kfpf_params_for(20);
  always.resample_ess_fraction = 1.0;
  KfPf thesis(test::station_for(m), always, 7);
  thesis.reset(test::known_start(m, 0.0));
  test::feed(thesis, samples, 30.0);
  EXPECT_GT(thesis.filter_state().resamplings, 5 * std::max(1L, known.filter_state().resamplings));
}

MagneticHeadingParams field_params() {
  MagneticHeadingParams p;
  p.enabled = true;
  return p;
}

/// The earth's field at 50° dip, 0.5 gauss, fixed frame.
const Eigen::Vector3d kField = 0.5 * Eigen::Vector3d(std::cos(0.87), 0.0, -std::sin(0.87));

/// Feeds `seconds` of the field as the tool sees it at `truth`, tracked as `tracked`.
std::optional<double> feed_field(const MagneticHeading& mag, MagneticHeadingState& s,
                                 const Eigen::Quaterniond& truth, const Eigen::Quaterniond& tracked,
                                 double seconds_total, const Eigen::Vector3d& field = kField) {
  // Each phase starts a period of its own (no mix with the phase before).
  s.sum.setZero();
  s.elapsed_s = 0.0;
  std::optional<double> last;
  const double dt = 0.01;
  for (double t = 0.0; t < seconds_total; t += dt) {
    if (auto c = mag.add(s, tracked, truth.conjugate() * field, dt)) {
      last = c;
    }
  }
  return last;
}

TEST(MagneticHeading, LearnsTheFieldThenMeasuresTheHeadingError) {
  const MagneticHeading mag(field_params());
  MagneticHeadingState s;
  const Eigen::Quaterniond truth(
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 0.1, 1.0).normalized()));
  // Nothing before the heading is known.
  EXPECT_FALSE(feed_field(mag, s, truth, truth, 2.0).has_value());
  EXPECT_FALSE(s.have_reference);
  mag.learn(s);
  feed_field(mag, s, truth, truth, 1.2);
  ASSERT_TRUE(s.have_reference);
  EXPECT_TRUE(s.reference.isApprox(kField, 1e-9));
  // Tracked 7° off in heading: the correction is −7°.
  const Eigen::Quaterniond tracked =
      Eigen::AngleAxisd(7.0 * kRadPerDeg, Eigen::Vector3d::UnitZ()) * truth;
  const auto correction = feed_field(mag, s, truth, tracked, 0.5);
  ASSERT_TRUE(correction.has_value());
  EXPECT_NEAR(*correction * kDegPerRad, -7.0, 0.01);
}

TEST(MagneticHeading, RejectsAFieldDisturbedInNormOrDip) {
  const MagneticHeading mag(field_params());
  MagneticHeadingState s;
  const Eigen::Quaterniond truth = Eigen::Quaterniond::Identity();
  mag.learn(s);
  feed_field(mag, s, truth, truth, 1.2);
  ASSERT_TRUE(s.have_reference);
  const Eigen::Quaterniond tracked(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  // Steel nearby: 20 % stronger.
  EXPECT_FALSE(feed_field(mag, s, truth, tracked, 1.0, 1.2 * kField).has_value());
  // A magnet turning the field 15° in dip.
  const Eigen::Vector3d dipped =
      Eigen::AngleAxisd(15.0 * kRadPerDeg, Eigen::Vector3d::UnitY()) * kField;
  EXPECT_FALSE(feed_field(mag, s, truth, tracked, 1.0, dipped).has_value());
  EXPECT_GE(s.rejected, 18);
  // 5 % and 5° are within VQF's bounds: used.
  const Eigen::Vector3d mild =
      1.05 * (Eigen::AngleAxisd(5.0 * kRadPerDeg, Eigen::Vector3d::UnitY()) * kField);
  EXPECT_TRUE(feed_field(mag, s, truth, tracked, 1.0, mild).has_value());
}

} // namespace
} // namespace fastrack::fusion
