// Fastening detectors: Rules 5-4..5-7 (acceleration) and 4-3..4-10 (acceleration + field).
#include "signals.hpp"

#include <fastrack/fusion/detectors/fastening_detector.hpp>
#include <fastrack/fusion/detectors/fastening_detector_mag.hpp>

#include <gtest/gtest.h>

namespace fastrack::fusion {
namespace {

using test::Signal;

struct Counts {
  int episodes = 0;
  int fastening_samples = 0;
  double first_onset = -1.0;
  double last_fastening = -1.0;
};

template <typename Detector, typename Step>
Counts run(const Signal& sig, Detector& det, Step step) {
  Counts c;
  for (const auto& s : sig.samples) {
    const bool f = step(det, s);
    if (det.onset()) {
      ++c.episodes;
      if (c.first_onset < 0) {
        c.first_onset = seconds(s.t);
      }
    }
    if (f) {
      ++c.fastening_samples;
      c.last_fastening = seconds(s.t);
    }
  }
  return c;
}

Counts accel_only(const Signal& sig) {
  AccelFasteningDetector det;
  return run(sig, det, [](AccelFasteningDetector& d, const ImuSample& s) {
    return d.update(s.t, to_eigen(s.accel));
  });
}

Counts with_mag(const Signal& sig) {
  MagFasteningDetector det;
  return run(sig, det, [](MagFasteningDetector& d, const ImuSample& s) {
    return d.update(s.t, to_eigen(s.accel), to_eigen(s.mag));
  });
}

TEST(AccelFastening, DetectsAFasteningOnceAndHoldsItContinuously) {
  Signal sig;
  sig.rest(1.0);
  sig.add(1.5, test::fastening(18.0, 3));
  sig.rest(1.0);
  const Counts c = accel_only(sig);
  EXPECT_EQ(c.episodes, 1);
  EXPECT_GE(c.first_onset, 1.0);
  EXPECT_LT(c.first_onset, 1.15); // three peaks within the first 0.1 s
  EXPECT_GT(c.last_fastening, 2.4);
  EXPECT_LT(c.last_fastening, 2.85); // ends within hold_s (0.3 s) of the last peak
  EXPECT_GT(c.fastening_samples, 140);
}

TEST(AccelFastening, TwoFasteningsAreTwoEpisodes) {
  Signal sig;
  sig.add(1.0, test::fastening(18.0, 4));
  sig.add(2.0, test::normal_motion);
  sig.add(1.0, test::fastening(18.0, 5));
  EXPECT_EQ(accel_only(sig).episodes, 2);
}

TEST(AccelFastening, NotOnFreeRunHandShakeOrNormalMotion) {
  Signal free_run; // high frequency, low magnitude
  free_run.add(3.0, test::free_run);
  EXPECT_EQ(accel_only(free_run).fastening_samples, 0);

  Signal shake; // low frequency, high magnitude: one peak every 1/3 s
  shake.add(3.0, test::hand_shake);
  EXPECT_EQ(accel_only(shake).fastening_samples, 0);

  Signal motion;
  motion.add(3.0, test::normal_motion);
  EXPECT_EQ(accel_only(motion).fastening_samples, 0);
}

TEST(AccelFastening, ThreePeaksSpreadOverMoreThanATenthAreNotAFastening) {
  AccelFasteningDetector det;
  TimeNs t = 0;
  auto feed = [&](double norm) {
    det.update(t, Eigen::Vector3d(0, 0, norm));
    t += from_seconds(0.01);
  };
  // Peaks 60 ms apart: the third falls 0.12 s after the first.
  for (int k = 0; k < 3; ++k) {
    feed(25.0);
    for (int i = 0; i < 5; ++i) {
      feed(9.8);
    }
  }
  EXPECT_EQ(det.episodes(), 0);
  // Peaks 30 ms apart: detected.
  for (int i = 0; i < 30; ++i) {
    feed(9.8);
  }
  for (int k = 0; k < 3; ++k) {
    feed(25.0);
    feed(9.8);
    feed(9.8);
  }
  EXPECT_EQ(det.episodes(), 1);
}

// The thesis sampled at 200 Hz for these rules (0.1 s × 200 Hz).
TEST(MagFastening, DetectsMotorUnderLoad) {
  Signal sig;
  sig.rate_hz = 200.0;
  sig.rest(1.0);
  sig.add(1.5, test::fastening(3.0, 7)); // the IMU at the damped bottom: a few m/s²
  sig.rest(1.0);
  const Counts c = with_mag(sig);
  EXPECT_EQ(c.episodes, 1);
  EXPECT_LT(c.first_onset, 1.15);
  EXPECT_GT(c.fastening_samples, 280);
}

TEST(MagFastening, NotOnFreeRunShakeOrMotion) {
  Signal free_run; // field moves (motor), IMU barely
  free_run.rate_hz = 200.0;
  free_run.add(3.0, [](double t, ImuSample& s) {
    s.mag += Eigen::Vector3d(0.15 * std::sin(2 * test::kPi * test::kMotorHz * t), 0.0, 0.0);
    s.accel += Eigen::Vector3d(0.3 * std::sin(2 * test::kPi * 37 * t), 0, 0);
  });
  EXPECT_EQ(with_mag(free_run).fastening_samples, 0);

  Signal shake; // IMU moves, the motor is off
  shake.rate_hz = 200.0;
  shake.add(3.0, test::hand_shake);
  EXPECT_EQ(with_mag(shake).fastening_samples, 0);

  Signal motion;
  motion.rate_hz = 200.0;
  motion.add(3.0, test::normal_motion);
  EXPECT_EQ(with_mag(motion).fastening_samples, 0);
}

} // namespace
} // namespace fastrack::fusion
