// The IMU rundown detector (fusion/rundown_detector.hpp) on the simulator's motor
// profiles: one onset per rundown across the durations (0.3–8 s), the amplitudes
// (1–15 m/s² RMS), tonal and broadband vibration and pauses up to 0.3 s, and none for
// a free-run in the air however strong its vibration.
#include <fastrack/fusion/detectors/rundown_detector.hpp>
#include <fastrack/sim/imu_model.hpp>
#include <fastrack/sim/random_streams.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

namespace fastrack::sim {
namespace {

constexpr double kPeriod = 0.01; // 100 Hz, the stations' rate
constexpr double kGravity = 9.81;

/// One run of the detector over a sequence of phases, fed as a station would be:
/// IMU samples from the simulator's sensor model, balancer readings at 100 Hz.
class Bench {
public:
  Bench(const MotorSignature& motor, std::uint64_t seed)
      : sensor_(ImuErrors{}, motor, kPeriod, Eigen::Vector3d::UnitZ(),
                make_rng(seed, RandomStream::Imu))
      , rng_(seed) {}

  /// The tool held still (on a bolt, or resting), motor `activity` for `duration`.
  void still(double duration, MotorActivity activity = MotorActivity::Off) {
    run(duration, activity, false);
  }
  /// The hand moves the tool (sways at ~0.1 m/s), motor `activity`.
  void moving(double duration, MotorActivity activity = MotorActivity::Off) {
    run(duration, activity, true);
  }
  int onsets() const { return onsets_; }
  const fusion::RundownDetector& detector() const { return detector_; }

private:
  void run(double duration, MotorActivity activity, bool move) {
    const auto n = static_cast<int>(std::lround(duration / kPeriod));
    for (int k = 0; k < n; ++k) {
      const double tau = k * kPeriod;
      const double w = 2.0 * std::numbers::pi * 0.7;
      InertialTruth truth;
      Eigen::Vector3d accel = Eigen::Vector3d::Zero();
      if (move) {
        // A sway of 25 mm at 0.7 Hz: what a hand does with a tool nothing holds.
        p_ = origin_ + 0.025 * Eigen::Vector3d(std::sin(w * tau), 0.7 * std::sin(0.8 * w * tau),
                                               0.3 * std::sin(1.2 * w * tau));
        accel = -0.025 * w * w *
                Eigen::Vector3d(std::sin(w * tau), 0.7 * 0.64 * std::sin(0.8 * w * tau),
                                0.3 * 1.44 * std::sin(1.2 * w * tau));
      } else {
        origin_ = p_;
      }
      truth.specific_force = accel + Eigen::Vector3d(0.0, 0.0, kGravity);
      MotorPhase phase;
      phase.activity = activity;
      phase.since_start = tau;
      phase.until_end = duration - tau;
      const ImuReading r = sensor_.measure(truth, phase);
      const TimeNs t = from_seconds(t_);
      // The balancer reads the tracked point (no vibration: sub-millimetre at hundreds of Hz).
      detector_.update_position(t, p_ + Eigen::Vector3d(noise(), noise(), noise()));
      detector_.update(t, r.accel, r.gyro);
      onsets_ += detector_.onset() ? 1 : 0;
      t_ += kPeriod;
    }
  }
  double noise() { return std::normal_distribution<double>(0.0, 0.0003)(rng_); }

  ImuSensorModel sensor_;
  fusion::RundownDetector detector_;
  std::mt19937_64 rng_;
  double t_ = 0.0;
  Eigen::Vector3d p_{0.1, -0.3, 0.2};
  Eigen::Vector3d origin_{0.1, -0.3, 0.2};
  int onsets_ = 0;
};

MotorSignature profile(MotorProfile p, double rms) {
  MotorSignature m;
  m.profile = p;
  m.rundown_rms = rms;
  m.freerun_accel = rms; // free-run as strong as the rundown: the motion tells them apart
  m.pause_rate_hz = 1.0; // stick-slip / pulse-unit pauses...
  m.pause_max_s = 0.3;   // ...up to 0.3 s
  return m;
}

struct Case {
  MotorProfile profile;
  double rms;
  /// The shortest rundown it is asked to detect (0.3 s: the range starts there).
  double shortest = 0.3;
  /// Electric only: the broadband share of the RMS (0 all tonal, 1 all broadband); below
  /// zero the simulator's default mix.
  double broadband_fraction = -1.0;
};

MotorSignature profile(const Case& c) {
  MotorSignature m = profile(c.profile, c.rms);
  if (c.broadband_fraction >= 0.0) {
    m.broadband_fraction = c.broadband_fraction;
  }
  return m;
}

class RundownProfiles : public ::testing::TestWithParam<Case> {};

TEST_P(RundownProfiles, OneOnsetPerRundownAtEveryDuration) {
  const Case c = GetParam();
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Bench bench(profile(c), seed);
    int rundowns = 0;
    bench.still(1.5);
    for (double duration : {0.3, 0.6, 1.5, 3.0, 8.0}) {
      if (duration < c.shortest) {
        continue;
      }
      bench.still(0.4);                              // settle at the bolt
      bench.still(duration, MotorActivity::Rundown); // the rundown
      bench.still(0.3);                              // the result, then away
      bench.moving(1.2);                             // to the next bolt
      ++rundowns;
      EXPECT_EQ(bench.onsets(), rundowns)
          << motor_profile_name(c.profile) << " " << c.rms << " m/s², seed " << seed << ", "
          << duration << " s rundown";
    }
  }
}

TEST_P(RundownProfiles, FreeRunInTheAirIsNoRundown) {
  const Case c = GetParam();
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Bench bench(profile(c), seed);
    bench.still(1.5);
    bench.moving(3.0, MotorActivity::FreeRun);
    bench.still(0.5);
    bench.moving(0.5, MotorActivity::FreeRun);
    EXPECT_EQ(bench.onsets(), 0) << motor_profile_name(c.profile) << " " << c.rms << " m/s², seed "
                                 << seed;
    // The same vibration with the tool held still is a rundown.
    bench.still(1.0, MotorActivity::Rundown);
    EXPECT_EQ(bench.onsets(), 1) << motor_profile_name(c.profile) << " " << c.rms << " m/s²";
  }
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  const double broadband = info.param.broadband_fraction;
  const std::string spectrum = broadband < 0.0 ? "" : broadband > 0.5 ? "_broadband" : "_tonal";
  return std::string(motor_profile_name(info.param.profile)) + spectrum + "_" +
         std::to_string(static_cast<int>(info.param.rms)) + "ms2";
}

INSTANTIATE_TEST_SUITE_P(
    Sim, RundownProfiles,
    ::testing::Values(Case{MotorProfile::Electric, 1.0}, Case{MotorProfile::Electric, 15.0},
                      Case{MotorProfile::Pneumatic, 1.0}, Case{MotorProfile::Pneumatic, 15.0},
                      Case{MotorProfile::Pulse, 1.0}, Case{MotorProfile::Pulse, 15.0},
                      Case{MotorProfile::Thesis, 22.0},
                      // The spectrum's two ends at the amplitudes' two ends.
                      Case{MotorProfile::Electric, 1.0, 0.3, 0.0},
                      Case{MotorProfile::Electric, 15.0, 0.3, 0.0},
                      Case{MotorProfile::Electric, 1.0, 0.3, 1.0},
                      Case{MotorProfile::Electric, 15.0, 0.3, 1.0}),
    case_name);

// The corner of the range: 0.3 s rundowns at 1 m/s² RMS, of which only 0.1 s is at full
// amplitude between the motor's 0.1 s ramps. A pulse tool's impulses at 18 Hz then leave
// the detector three to five, two samples above its limit each: the evidence suffices at
// the last impulses, and the onset comes as the tool rests on the bolt after the
// rundown. Three impulses (six samples) are as much as two knocks ring, and are not
// taken: on 100 seeds 97 of the pulse tool's are found (3 with three impulses), all of
// the pneumatic tool's.
TEST(RundownShortest, ZeroPointThreeSecondsAtOneMetrePerSecondSquared) {
  for (MotorProfile p : {MotorProfile::Pneumatic, MotorProfile::Pulse}) {
    int found = 0;
    const int seeds = 50;
    for (int seed = 1; seed <= seeds; ++seed) {
      Bench bench(profile(p, 1.0), static_cast<std::uint64_t>(seed));
      bench.still(1.5);
      bench.still(0.3, MotorActivity::Rundown);
      bench.still(0.3); // the result, then away
      bench.moving(1.0);
      EXPECT_LE(bench.onsets(), 1) << motor_profile_name(p) << " seed " << seed;
      found += bench.onsets() == 1 ? 1 : 0;
    }
    EXPECT_GE(found, p == MotorProfile::Pulse ? seeds - 3 : seeds) << motor_profile_name(p);
  }
}

TEST(RundownTones, AliasedToneNearTheSampleRateStillCounts) {
  // A motor tone at 2.2× the sample rate aliases to 20 Hz, one at 201.5 Hz to 1.5 Hz: the
  // detector tests the departure from the slow mean, not a frequency band.
  for (const std::array<double, 2> tones : {std::array{220.0, 61.0}, std::array{201.5, 99.0}}) {
    MotorSignature m = profile(MotorProfile::Electric, 3.0);
    m.tones_hz = tones;
    m.broadband_fraction = 0.0;
    Bench bench(m, 7);
    bench.still(1.5);
    bench.still(0.4);
    bench.still(1.0, MotorActivity::Rundown);
    bench.still(0.3);
    bench.moving(1.0);
    EXPECT_EQ(bench.onsets(), 1) << tones[0] << " Hz";
  }
}

TEST(RundownPauses, APauseUpTo0_3sDoesNotSplitOneLongerDoes) {
  // Exactly: vibration, a pause, vibration, with the tool held on the bolt throughout.
  MotorSignature m = profile(MotorProfile::Pneumatic, 5.0);
  m.pause_rate_hz = 0.0;
  Bench bench(m, 3);
  bench.still(1.5);
  bench.still(0.8, MotorActivity::Rundown);
  bench.still(0.3);
  bench.still(0.8, MotorActivity::Rundown);
  EXPECT_EQ(bench.onsets(), 1) << "a 0.3 s pause is inside the rundown";
  bench.still(1.0);
  bench.still(0.8, MotorActivity::Rundown);
  EXPECT_EQ(bench.onsets(), 2) << "1 s of quiet at the bolt ends it: a new rundown";
}

TEST(RundownKnocks, AKnockOnAResistingToolIsNoRundown) {
  fusion::RundownDetector detector;
  const Eigen::Vector3d g(0.0, 0.0, kGravity);
  int onsets = 0;
  for (int k = 0; k < 600; ++k) {
    const TimeNs t = from_seconds(k * kPeriod);
    detector.update_position(t, Eigen::Vector3d(0.1, -0.3, 0.2));
    // A 4 g knock every 2 s, ringing for 30 ms (BROAD's tapping trials).
    const int phase = (k + 100) % 200; // the first 1 s at rest
    const double ring = phase < 3 ? 40.0 * std::pow(-0.5, phase) : 0.0;
    detector.update(t, g + Eigen::Vector3d(ring, 0.3 * ring, 0.0), Eigen::Vector3d::Zero());
    onsets += detector.onset() ? 1 : 0;
  }
  EXPECT_EQ(onsets, 0);
}

TEST(RundownKnocks, TwoKnocksInQuickSuccessionAreNoRundown) {
  // Two knocks 0.05..0.25 s apart, each ringing for 30 ms: together they give the
  // evidence, but no more vibration than two knocks ring.
  for (int gap = 5; gap <= 25; gap += 5) {
    fusion::RundownDetector detector;
    const Eigen::Vector3d g(0.0, 0.0, kGravity);
    int onsets = 0;
    for (int k = 0; k < 300; ++k) {
      const TimeNs t = from_seconds(k * kPeriod);
      detector.update_position(t, Eigen::Vector3d(0.1, -0.3, 0.2));
      const int first = k - 100;
      const int second = k - 100 - gap;
      const auto ring = [](int i) { return i >= 0 && i < 3 ? 40.0 * std::pow(-0.5, i) : 0.0; };
      const double a = ring(first) + ring(second);
      detector.update(t, g + Eigen::Vector3d(a, 0.3 * a, 0.0), Eigen::Vector3d::Zero());
      onsets += detector.onset() ? 1 : 0;
    }
    EXPECT_EQ(onsets, 0) << "knocks " << gap * 10 << " ms apart";
  }
}

} // namespace
} // namespace fastrack::sim
