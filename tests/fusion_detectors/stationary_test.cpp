// Stationary detectors: Rule 4-1 (IMU), Table 5-1 / Rules 5-1..5-3 (fuzzy), Rule 6-4.
#include "signals.hpp"

#include <fastrack/fusion/detectors/stationary_detector.hpp>
#include <fastrack/fusion/detectors/stationary_detector_fuzzy.hpp>
#include <fastrack/fusion/detectors/stationary_detector_position.hpp>

#include <gtest/gtest.h>

namespace fastrack::fusion {
namespace {

using test::Signal;

// Position samples alongside the IMU: still at `p0`, or moving at `velocity`.
struct Track {
  Eigen::Vector3d p0{0.3, -0.2, 0.9};
  Eigen::Vector3d velocity{0, 0, 0};
  std::mt19937_64 rng{5};
  std::normal_distribution<double> noise{0.0, 0.0001}; // encoder quantisation
  PositionSample at(TimeNs t) {
    PositionSample s;
    s.t = t;
    s.p = p0 + velocity * seconds(t) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    return s;
  }
};

// First time (s) the detector said stationary, or -1; and whether it was at the end.
struct Outcome {
  double first = -1.0;
  bool at_end = false;
  int stationary_samples = 0;
};

template <typename Step>
Outcome run(const Signal& sig, Step step) {
  Outcome out;
  for (const auto& s : sig.samples) {
    const bool st = step(s);
    if (st && out.first < 0) {
      out.first = seconds(s.t);
    }
    out.stationary_samples += st ? 1 : 0;
    out.at_end = st;
  }
  return out;
}

Outcome rule_4_1(const Signal& sig) {
  ImuStationaryDetector det;
  return run(sig, [&](const ImuSample& s) {
    return det.update(s.t, to_eigen(s.accel), to_eigen(s.gyro));
  });
}

TEST(ImuStationary, Rule41FiresAfterOneSecondAtRest) {
  Signal sig;
  sig.add(1.0, test::normal_motion);
  sig.rest(2.5);
  const Outcome o = rule_4_1(sig);
  EXPECT_TRUE(o.at_end);
  EXPECT_GE(o.first, 1.95); // a full second of rest first
  EXPECT_LE(o.first, 2.05);

  ImuStationaryDetector det;
  for (const auto& s : sig.samples) {
    det.update(s.t, to_eigen(s.accel), to_eigen(s.gyro));
  }
  EXPECT_LT((det.mean_accel() - Eigen::Vector3d(0, 0, test::kG)).norm(), 0.01);
}

TEST(ImuStationary, Rule41NotOnMotionSpinOrTremor) {
  Signal motion;
  motion.add(4.0, test::normal_motion);
  EXPECT_EQ(rule_4_1(motion).stationary_samples, 0);

  Signal spin; // constant specific force, but turning
  spin.add(4.0, test::spin_on_wire);
  EXPECT_EQ(rule_4_1(spin).stationary_samples, 0);

  Signal tremor; // held in a hand: small, fast fluctuation
  tremor.add(4.0, [](double t, ImuSample& s) {
    s.accel += Eigen::Vector3d(0.25 * std::sin(2 * test::kPi * 8 * t), 0, 0);
  });
  EXPECT_EQ(rule_4_1(tremor).stationary_samples, 0);
}

// The "KF-filtered" signals of §5.3.1, emulated by first-order smoothing.
struct Smoothed {
  Eigen::Vector3d omega{0, 0, 0};
  Eigen::Vector3d accel{0, 0, test::kG};
  void update(const ImuSample& s) {
    omega += 0.3 * (to_eigen(s.gyro) - omega);
    accel += 0.3 * (to_eigen(s.accel) - accel);
  }
};

Outcome fuzzy(const Signal& sig, Track track) {
  FuzzyStationaryDetector det;
  Smoothed kf;
  return run(sig, [&](const ImuSample& s) {
    const PositionSample p = track.at(s.t);
    det.update_position(p.t, to_eigen(p.p));
    kf.update(s);
    return det.update_imu(s.t, kf.omega, kf.accel, to_eigen(s.accel));
  });
}

TEST(FuzzyStationary, Table51RulesGiveStaticQuasiStaticAndMoving) {
  FuzzyStationaryDetector det;
  EXPECT_LT(det.infer(0.0, 0.0), 0.2);          // Low ∧ Low → Static
  EXPECT_NEAR(det.infer(0.04, 0.0), 0.5, 0.01); // Med ∧ Low → Quasi-static
  EXPECT_NEAR(det.infer(0.0, 0.1), 0.5, 0.01);  // Low ∧ Med → Quasi-static
  EXPECT_GT(det.infer(0.04, 0.1), 0.8);         // Med ∧ Med → Moving (others)
  EXPECT_GT(det.infer(1.0, 0.0), 0.8);          // High → Moving
  EXPECT_GT(det.infer(0.0, 1.0), 0.8);
}

TEST(FuzzyStationary, Rule51FiresWithinATenthOfASecondAtRest) {
  Signal sig;
  sig.add(1.0, test::normal_motion);
  sig.rest(1.0);
  const Outcome o = fuzzy(sig, Track{});
  EXPECT_TRUE(o.at_end);
  EXPECT_GT(o.first, 1.05);
  EXPECT_LT(o.first, 1.4);
}

TEST(FuzzyStationary, SpinningOnTheWireIsNotStationary) {
  Signal spin;
  spin.add(3.0, test::spin_on_wire); // position still, tool rotating
  EXPECT_EQ(fuzzy(spin, Track{}).stationary_samples, 0);
}

TEST(FuzzyStationary, MovingPositionOrMotionIsNotStationary) {
  Signal glide; // the IMU sees nothing (constant velocity), the balancer sees the travel
  glide.rest(3.0);
  Track moving;
  moving.velocity = {0.1, 0.0, 0.0};
  EXPECT_EQ(fuzzy(glide, moving).stationary_samples, 0);

  Signal motion;
  motion.add(3.0, test::normal_motion);
  EXPECT_EQ(fuzzy(motion, Track{}).stationary_samples, 0);
}

Outcome rule_6_4(const Signal& sig, Track track) {
  PositionStationaryDetector det;
  return run(sig, [&](const ImuSample& s) {
    const PositionSample p = track.at(s.t);
    det.update_position(p.t, to_eigen(p.p));
    return det.update_imu(s.t, to_eigen(s.accel), to_eigen(s.gyro));
  });
}

TEST(PositionStationary, Rule64FiresAfterTStationary) {
  Signal sig;
  sig.add(1.0, test::normal_motion);
  sig.rest(2.0);
  const Outcome o = rule_6_4(sig, Track{});
  EXPECT_TRUE(o.at_end);
  EXPECT_GE(o.first, 1.95);
  EXPECT_LE(o.first, 2.1);
}

TEST(PositionStationary, Rule64NotWhenSpinningGlidingOrMoving) {
  Signal spin;
  spin.add(3.0, test::spin_on_wire);
  EXPECT_EQ(rule_6_4(spin, Track{}).stationary_samples, 0);

  Signal glide;
  glide.rest(3.0);
  Track moving;
  moving.velocity = {0.0, 0.05, 0.0};
  EXPECT_EQ(rule_6_4(glide, moving).stationary_samples, 0);

  Signal motion;
  motion.add(3.0, test::normal_motion);
  EXPECT_EQ(rule_6_4(motion, Track{}).stationary_samples, 0);
}

TEST(PositionStationary, LeavesStationaryWhenThePositionMoves) {
  Signal sig;
  sig.rest(3.0);
  PositionStationaryDetector det;
  Track track;
  bool was = false;
  bool after = true;
  for (const auto& s : sig.samples) {
    if (seconds(s.t) > 2.0) {
      track.p0.x() += 0.0005; // the tool starts to slide on the balancer
    }
    const PositionSample p = track.at(s.t);
    det.update_position(p.t, to_eigen(p.p));
    const bool st = det.update_imu(s.t, to_eigen(s.accel), to_eigen(s.gyro));
    if (seconds(s.t) > 1.5 && seconds(s.t) < 2.0) {
      was = was || st;
    }
    after = st;
  }
  EXPECT_TRUE(was);
  EXPECT_FALSE(after);
}

} // namespace
} // namespace fastrack::fusion
