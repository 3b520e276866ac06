// The balancer error estimate (fusion/balancer_drift.hpp): what a rest, the
// holder's seat and a bolt tell it, and that motion it cannot see is not taken
// for drift.
#include <fastrack/fusion/trackers/kfpf/balancer_drift.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fastrack::fusion {
namespace {

constexpr double kDt = 0.01;     // 100 Hz balancer
constexpr double kSigma = 0.004; // 7 mm / √3
constexpr double kBound = 0.007;

BalancerDrift fresh(BalancerDriftParams params = {}) {
  BalancerDrift d;
  d.reset(params, kSigma, kBound);
  return d;
}

// A still tool at `point` whose reading drifts by `rate` from `error0`.
Eigen::Vector3d reading(const Eigen::Vector3d& point, const Eigen::Vector3d& error0,
                        const Eigen::Vector3d& rate, double t) {
  return point + error0 + rate * t;
}

TEST(BalancerDrift, SeatMeasuresTheErrorAndTheRestItsRate) {
  BalancerDrift d = fresh();
  const Eigen::Vector3d seat(0.13, -0.30, 0.21);
  const Eigen::Vector3d e0(0.003, -0.002, 0.001);
  const Eigen::Vector3d rate(0.0005, 0.0, -0.0008); // m/s, within the thesis' sinusoids
  double t = 0.0;
  d.measure_at_rest(reading(seat, e0, rate, t));
  d.seat(seat);
  for (int k = 0; k < 300; ++k) { // 3 s seated
    t += kDt;
    d.predict(kDt);
    ASSERT_TRUE(d.measure_at_rest(reading(seat, e0, rate, t)));
  }
  EXPECT_LT((d.offset() - (e0 + rate * t)).norm(), 0.0005);
  // The rate is a random process (the oscillator's): a steady one is learnt shrunk,
  // but with its direction.
  EXPECT_GT(d.rate().dot(rate) / rate.squaredNorm(), 0.3);
  EXPECT_LT(d.rate().dot(rate) / rate.squaredNorm(), 1.1);
  // Lifted: 2 s of motion the estimate cannot see; it runs on at the rate it learnt
  // and grows less sure.
  const Eigen::Vector3d held = d.offset();
  const double sigma_seated = std::sqrt(d.offset_covariance().trace());
  d.end_rest();
  for (int k = 0; k < 200; ++k) {
    d.predict(kDt);
  }
  EXPECT_GT((d.offset() - held).dot(rate), 0.0);
  // (The offset wanders through its rate only, and the rest measured the rate: it
  // grows back smoothly, 1.36× in these 2 s.)
  EXPECT_GT(std::sqrt(d.offset_covariance().trace()), 1.25 * sigma_seated);
}

// The thesis' error (Fig. 6-15): per axis a sinusoid of amplitude 7 mm / √3.
Eigen::Vector3d sinusoid_error(const Eigen::Vector3d& w, const Eigen::Vector3d& phase, double t) {
  return kSigma * Eigen::Vector3d(std::sin(w.x() * t + phase.x()), std::sin(w.y() * t + phase.y()),
                                  std::sin(w.z() * t + phase.z()));
}

TEST(BalancerDrift, UnseenTheErrorIsPredictedToSwingBackNotHeld) {
  // Seated 3 s while the error passes the top of its swing, then 6 s of motion that
  // nothing observes (a free-run, a change of face). The error turns back; a model
  // that holds the last offset (or relaxes it over 30 s) is off by what it turned.
  const Eigen::Vector3d seat(0.13, -0.30, 0.21);
  for (const double w : {0.1, 0.15, 0.3}) { // the thesis' three frequencies
    SCOPED_TRACE(w);
    const Eigen::Vector3d ws = Eigen::Vector3d::Constant(w);
    // At the top of the swing at t = 3 s on x, rising on y, falling on z.
    const Eigen::Vector3d phase(std::numbers::pi / 2 - 3.0 * w, -3.0 * w,
                                std::numbers::pi - 3.0 * w);
    BalancerDrift d = fresh();
    double t = 0.0;
    d.measure_at_rest(seat + sinusoid_error(ws, phase, t));
    d.seat(seat);
    for (int k = 0; k < 300; ++k) {
      t += kDt;
      d.predict(kDt);
      ASSERT_TRUE(d.measure_at_rest(seat + sinusoid_error(ws, phase, t)));
    }
    const Eigen::Vector3d held = d.offset();
    d.end_rest();
    for (int k = 0; k < 600; ++k) {
      t += kDt;
      d.predict(kDt);
    }
    const Eigen::Vector3d truth = sinusoid_error(ws, phase, t);
    EXPECT_LT((d.offset() - truth).norm(), 0.8 * (held - truth).norm())
        << "predicted " << d.offset().transpose() << " truth " << truth.transpose();
    // Past its top, the x error is predicted to come back down.
    EXPECT_LT(d.offset().x(), held.x() - 0.1 * kSigma);
  }
}

TEST(BalancerDrift, LongUnseenTheEstimateReturnsToThePrior) {
  // The process noise keeps the oscillator at its stationary spread: σₑ for the
  // offset, ωσₑ for the rate, whatever the step.
  BalancerDriftParams params;
  for (const double step : {0.01, 0.5, 7.0}) {
    SCOPED_TRACE(step);
    BalancerDrift d = fresh(params);
    const Eigen::Vector3d seat(0.0, 0.0, 0.0);
    d.measure_at_rest({0.003, 0.0, -0.002});
    d.seat(seat);
    for (int k = 0; k < 100; ++k) { // 1 s seated: beyond the roll-back of end_rest()
      d.predict(kDt);
      ASSERT_TRUE(d.measure_at_rest({0.003, 0.0, -0.002}));
    }
    d.end_rest();
    ASSERT_LT(d.offset_covariance()(0, 0), 0.1 * kSigma * kSigma);
    for (double t = 0.0; t < 300.0; t += step) {
      d.predict(step);
    }
    EXPECT_NEAR(d.offset_covariance()(0, 0), kSigma * kSigma, 0.02 * kSigma * kSigma);
    EXPECT_NEAR(d.offset_covariance()(2, 2), kSigma * kSigma, 0.02 * kSigma * kSigma);
    EXPECT_LT(d.offset().norm(), 0.01 * kSigma);
    const double rate_sigma = params.frequency_rad_s * kSigma;
    EXPECT_LT(d.rate().norm(), 0.01 * rate_sigma);
  }
}

TEST(BalancerDrift, ARestWithoutASeatLearnsTheRateNotTheOffset) {
  BalancerDrift d = fresh();
  const Eigen::Vector3d point(-0.4, -0.34, 0.2);
  const Eigen::Vector3d e0(0.004, 0.0, 0.0);
  const Eigen::Vector3d rate(0.0, 0.0007, 0.0);
  double t = 0.0;
  d.measure_at_rest(reading(point, e0, rate, t));
  for (int k = 0; k < 300; ++k) {
    t += kDt;
    d.predict(kDt);
    ASSERT_TRUE(d.measure_at_rest(reading(point, e0, rate, t)));
  }
  // The rest point is unknown, so the offset stays as uncertain as it was: it has
  // only followed the reading's change (rate·t), not found e0, and the error being
  // zero-mean, the change is taken about zero (from −½ to +½ of it, about).
  EXPECT_GT(d.offset().y(), 0.3 * rate.y() * t);
  EXPECT_LT(d.offset().y(), 0.7 * rate.y() * t);
  EXPECT_NEAR(d.offset().x(), 0.0, 0.0005);
  EXPECT_GT(std::sqrt(d.offset_covariance()(0, 0)), 0.8 * kSigma);
  EXPECT_GT(d.rate().y(), 0.3 * rate.y());
}

TEST(BalancerDrift, MotionSeenLateIsRolledBackNotTakenForDrift) {
  BalancerDrift d = fresh();
  const Eigen::Vector3d seat(0.13, -0.30, 0.21);
  d.measure_at_rest(seat);
  d.seat(seat);
  for (int k = 0; k < 200; ++k) {
    d.predict(kDt);
    ASSERT_TRUE(d.measure_at_rest(seat));
  }
  // A slow lift the stillness test has not caught yet: the estimate follows it as
  // drift (1 mm in 0.16 s) until the reading has moved beyond the rest gate.
  Eigen::Vector3d z = seat;
  bool gated = false;
  for (int k = 1; k <= 40 && !gated; ++k) {
    z.z() = seat.z() + 0.000004 * k * k;
    d.predict(kDt);
    gated = !d.measure_at_rest(z);
  }
  ASSERT_TRUE(gated);
  d.end_rest();
  EXPECT_LT(d.offset().norm(), 0.0003) << d.offset().transpose();
  EXPECT_LT(d.rate().norm(), 0.0003) << d.rate().transpose();
}

TEST(BalancerDrift, BoltSharesTheResidualByWhatIsUncertain) {
  const Eigen::Vector3d lever(0.16, 0.0, -0.04);
  const Eigen::Vector3d residual(0.0, 0.004, 0.0); // across the lever: offset or heading
  const Eigen::Matrix3d tight_heading = Eigen::Vector3d(1e-6, 1e-6, 1e-6).asDiagonal();
  const Eigen::Matrix3d loose_heading = Eigen::Vector3d(1e-6, 1e-6, 0.05 * 0.05).asDiagonal();

  // Offset unknown (prior 4 mm), heading sure: the offset takes it.
  BalancerDrift unsure_offset = fresh();
  const auto a = unsure_offset.fix_at_bolt(residual, lever, tight_heading);
  ASSERT_TRUE(a.has_value());
  EXPECT_NEAR(unsure_offset.offset().y(), -0.0031, 0.0004); // r = −ẽ: 4²/(4²+2²) of it
  EXPECT_LT(std::abs(a->rotation.z()), 1e-4);

  // Offset just measured at the seat, heading unsure: the heading takes it.
  BalancerDrift sure_offset = fresh();
  const Eigen::Vector3d seat(0.0, 0.0, 0.0);
  sure_offset.measure_at_rest(seat);
  sure_offset.seat(seat);
  sure_offset.end_rest();
  const auto b = sure_offset.fix_at_bolt(residual, lever, loose_heading);
  ASSERT_TRUE(b.has_value());
  EXPECT_LT(std::abs(sure_offset.offset().y()), 0.0015);
  // δθ × lever ≈ residual: a turn about z of about residual / 0.16 m.
  EXPECT_GT(b->rotation.z(), 0.5 * 0.004 / 0.16);
}

TEST(BalancerDrift, ABoltFarOffThePredictionIsGatedOut) {
  BalancerDrift d = fresh();
  const Eigen::Matrix3d heading = Eigen::Vector3d(1e-6, 1e-6, 1e-4).asDiagonal();
  EXPECT_FALSE(d.fix_at_bolt({0.0, 0.05, 0.0}, {0.16, 0.0, 0.0}, heading).has_value());
  EXPECT_EQ(d.offset().norm(), 0.0);
}

TEST(BalancerDrift, TheOffsetNeverExceedsTheStationsBound) {
  BalancerDrift d = fresh();
  d.measure_at_rest({0.02, 0.0, 0.0});
  d.seat({0.0, 0.0, 0.0}); // says the error is 20 mm: more than max_error
  EXPECT_LE(d.offset().norm(), kBound + 1e-12);
  for (int k = 0; k < 100; ++k) {
    d.predict(0.1);
    EXPECT_LE(d.offset().norm(), kBound + 1e-12);
  }
}

TEST(BalancerDrift, AtTheBoundTheEstimateStillFollowsTheRestsDrift) {
  // A seat 3.3 mm off in y puts the estimate at [0, −5.3, 1] mm while the error is
  // [0, −2, 1]; then, resting on, the error rises in z at 1 mm/s for 6 s (its norm stays
  // under 5.4 mm). The estimate's change must follow the reading's, with a rate the
  // drift can have, even where the estimate meets the 7 mm bound (z above 4.9 mm):
  // clamped behind the filter's back, it stopped at the bound while its rate ran away to
  // metres per second (tilted faces, pneumatic seed 121: S1 and S2 off by 12 mm).
  BalancerDrift d = fresh();
  const Eigen::Vector3d point(0.1, -0.4, 0.2);
  const Eigen::Vector3d e0(0.0, -0.002, 0.001);
  const Eigen::Vector3d rate(0.0, 0.0, 0.001);
  d.measure_at_rest(point + e0);
  d.seat(point + Eigen::Vector3d(0.0, 0.0033, 0.0));
  const Eigen::Vector3d start = d.offset();
  ASSERT_NEAR(start.y(), -0.0053, 0.0005);
  double t = 0.0;
  for (int k = 0; k < 600; ++k) {
    t += kDt;
    d.predict(kDt);
    ASSERT_TRUE(d.measure_at_rest(reading(point, e0, rate, t)));
    ASSERT_LE(d.offset().norm(), kBound + 1e-12);
    ASSERT_LT(d.rate().norm(), 0.003) << "at " << t << " s";
  }
  // Up to the bound the estimate moved with the reading: along the ball's surface from
  // there (the projection), never back.
  EXPECT_GT(d.offset().z() - start.z(), 0.0035);
}

TEST(BalancerDrift, WithoutAStationErrorItIsInactive) {
  BalancerDrift d;
  d.reset({}, 0.0, 0.0);
  EXPECT_FALSE(d.active());
  BalancerDriftParams off;
  off.enabled = false;
  d.reset(off, kSigma, kBound);
  EXPECT_FALSE(d.active());
  d.reset({}, kSigma, kBound);
  EXPECT_TRUE(d.active());
}

} // namespace
} // namespace fastrack::fusion
