// Taps: every changed sample lies inside a tap perturbation.toml lists, every listed tap
// changes its onset sample by exactly its peak and direction (cut at the range), taps
// keep to the truth state asked for, and nothing but imu.log changes.
#include "perturb_test_support.hpp"

#include <fastrack/protocol/gx2.hpp>
#include <fastrack/testsupport/temp_dir.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fastrack::perturb::test {
namespace {

using testsupport::TempDir;

constexpr std::size_t kFirst = 9000; // trial 15: 9 s at rest, then 11 s moving
constexpr std::size_t kCount = 5714;
constexpr double kG = gx2::kMetresPerSecond2PerG;
constexpr double kRad = std::numbers::pi / 180.0;

struct RecordedTap {
  std::uint64_t sample = 0;
  TimeNs t = 0;
  TimeNs window = 0;
  double peak_g = 0.0;
  Eigen::Vector3d direction;
  double gyro_peak_dps = 0.0;
  Eigen::Vector3d gyro_direction;
};

std::vector<RecordedTap> recorded_taps(const toml::table& rec) {
  std::vector<RecordedTap> taps;
  if (const toml::array* list = rec["taps"]["tap"].as_array()) {
    for (const toml::node& n : *list) {
      const toml::table& t = *n.as_table();
      RecordedTap r;
      r.sample = static_cast<std::uint64_t>(t["sample"].value_or(std::int64_t{-1}));
      r.t = t["t_ns"].value_or(TimeNs{0});
      r.window = t["window_ns"].value_or(TimeNs{0});
      r.peak_g = t["peak_g"].value_or(0.0);
      r.direction = vec3(t["direction"]);
      r.gyro_peak_dps = t["gyro_peak_dps"].value_or(0.0);
      r.gyro_direction = vec3(t["gyro_direction"]);
      taps.push_back(r);
    }
  }
  return taps;
}

/// The reading after a disturbance, cut at ±range as the sensor would.
double clipped(double reading, double delta, double range) {
  return std::clamp(reading + delta, std::min(-range, reading), std::max(range, reading));
}

TEST(PerturbTaps, AppearWhereTheRecordSaysAndNowhereElse) {
  TempDir dir("perturb-taps");
  cut_session(broad_15(), dir / "src", kFirst, kCount);
  PerturbOptions o = options(dir / "src", dir / "out", 7);
  o.taps.rate_hz = 1.0;
  o.taps.peak_g = 3.0;
  const PerturbationReport report = perturb_session(o);

  const std::vector<ImuSample> before = imu_samples(dir / "src");
  const std::vector<ImuSample> after = imu_samples(dir / "out");
  const toml::table rec = read_record(dir / "out");
  const std::vector<RecordedTap> taps = recorded_taps(rec);
  ASSERT_EQ(before.size(), after.size());
  ASSERT_GE(taps.size(), 8U); // ~20 expected in 20 s at 1 Hz
  EXPECT_EQ(rec["taps"]["count"].value_or(std::int64_t{-1}),
            static_cast<std::int64_t>(taps.size()));
  EXPECT_EQ(taps.size(), report.taps.size());

  std::size_t changed = 0;
  for (std::size_t i = 0; i < after.size(); ++i) {
    EXPECT_EQ(after[i].t, before[i].t) << "sample " << i;
    EXPECT_EQ(after[i].device_ticks, before[i].device_ticks) << "sample " << i;
    EXPECT_EQ(after[i].mag, before[i].mag) << "sample " << i;
    if (after[i].accel == before[i].accel && after[i].gyro == before[i].gyro) {
      continue;
    }
    ++changed;
    const bool inside = std::any_of(taps.begin(), taps.end(), [&](const RecordedTap& tap) {
      return after[i].t >= tap.t && after[i].t < tap.t + tap.window;
    });
    EXPECT_TRUE(inside) << "sample " << i << " changed outside every recorded tap";
  }
  EXPECT_EQ(static_cast<std::int64_t>(changed), rec["changed_samples"].value_or(std::int64_t{-1}));

  for (const RecordedTap& tap : taps) {
    ASSERT_LT(tap.sample, after.size());
    const ImuSample& a = before[tap.sample];
    const ImuSample& b = after[tap.sample];
    EXPECT_EQ(b.t, tap.t);
    EXPECT_GE(tap.peak_g, 0.5 * o.taps.peak_g);
    EXPECT_LE(tap.peak_g, o.taps.peak_g);
    EXPECT_NEAR(tap.direction.norm(), 1.0, 1e-12);
    EXPECT_GE(tap.window, 16'000'000); // 5 time constants of a 10..20 ms (to 5 %) decay
    EXPECT_LE(tap.window, 34'000'000);
    // At the onset the envelope is 1: the full peak, along the recorded direction. Taps
    // overlapping an earlier one add up; these are rare at 1 Hz, so skip those.
    const bool alone = std::none_of(taps.begin(), taps.end(), [&](const RecordedTap& other) {
      return other.t < tap.t && tap.t < other.t + other.window;
    });
    if (!alone) {
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const double want =
          clipped(a.accel[static_cast<std::size_t>(k)] / kG, tap.peak_g * tap.direction[k], 5.0) *
          kG;
      EXPECT_NEAR(b.accel[static_cast<std::size_t>(k)], want, 1e-5 * kG)
          << "tap at sample " << tap.sample << " axis " << k;
      const double want_rate =
          clipped(a.gyro[static_cast<std::size_t>(k)],
                  tap.gyro_peak_dps * tap.gyro_direction[k] * kRad, 300.0 * kRad);
      EXPECT_NEAR(b.gyro[static_cast<std::size_t>(k)], want_rate, 1e-6)
          << "tap at sample " << tap.sample << " axis " << k;
    }
  }
  // Only imu.log is touched.
  for (const char* f : {"station.toml", "can.log", "truth.csv"}) {
    EXPECT_TRUE(read_file(dir / "src" / f) == read_file(dir / "out" / f)) << f;
  }
}

TEST(PerturbTaps, KeepToTheTruthStateAskedFor) {
  TempDir dir("perturb-taps-state");
  cut_session(broad_15(), dir / "src", kFirst, kCount);
  const std::vector<std::string> states = truth_states(dir / "src");
  for (const TapWhen when : {TapWhen::Moving, TapWhen::AtRest}) {
    const auto out = dir / to_string(when);
    PerturbOptions o = options(dir / "src", out, 11);
    o.taps.rate_hz = 2.0;
    o.taps.when = when;
    const PerturbationReport r = perturb_session(o);
    ASSERT_GE(r.taps.size(), 5U) << to_string(when);
    for (const Tap& tap : r.taps) {
      ASSERT_LT(tap.sample, states.size());
      EXPECT_EQ(states[tap.sample], when == TapWhen::Moving ? "moving" : "stationary")
          << "tap at sample " << tap.sample;
    }
    EXPECT_EQ(read_record(out)["taps"]["when"].value_or(std::string()), to_string(when));
  }
}

TEST(PerturbTaps, AreCutAtTheSensorRange) {
  TempDir dir("perturb-taps-clip");
  cut_session(broad_15(), dir / "src", kFirst, 3000);
  PerturbOptions o = options(dir / "src", dir / "out", 2);
  o.taps.rate_hz = 2.0;
  o.taps.peak_g = 30.0;
  o.taps.gyro_min_dps = 400.0; // beyond the gyro's 300 °/s as well
  o.taps.gyro_max_dps = 500.0;
  const PerturbationReport r = perturb_session(o);
  ASSERT_GE(r.taps.size(), 3U);
  EXPECT_GT(r.imu.clipped_samples, 0U);
  const std::vector<ImuSample> before = imu_samples(dir / "src");
  const std::vector<ImuSample> after = imu_samples(dir / "out");
  for (std::size_t i = 0; i < after.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const double limit =
          std::max(5.0 * kG, std::abs(before[i].accel[static_cast<std::size_t>(k)]));
      EXPECT_LE(std::abs(after[i].accel[static_cast<std::size_t>(k)]), limit * (1.0 + 1e-7))
          << "sample " << i;
      const double rate_limit =
          std::max(300.0 * kRad, std::abs(before[i].gyro[static_cast<std::size_t>(k)]));
      EXPECT_LE(std::abs(after[i].gyro[static_cast<std::size_t>(k)]), rate_limit * (1.0 + 1e-7))
          << "sample " << i;
    }
  }
  std::uint64_t per_tap = 0;
  for (const Tap& tap : r.taps) {
    per_tap += tap.clipped_samples;
  }
  EXPECT_GE(per_tap, r.imu.clipped_samples);
}

} // namespace
} // namespace fastrack::perturb::test
