// The shared BROAD sessions (data/README.md) decoded end to end: imu.log through the
// GX2 parser and clocks, can.log through the balancer assembler and cardan kinematics,
// both checked against truth.csv.
#include <fastrack/config/station.hpp>
#include <fastrack/session/session_reader.hpp>
#include <fastrack/session/station_geometry.hpp>
#include <fastrack/session/truth_csv.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>

namespace fs = fastrack::session;
using fastrack::TimeNs;

namespace {

std::filesystem::path session_dir(const char* name) {
  return std::filesystem::path(FASTRACK_SHARED_DIR) / "data" / "broad" / name;
}

class BroadSession : public ::testing::TestWithParam<const char*> {};

} // namespace

TEST_P(BroadSession, ImuDecodesCleanlyAcrossTheTimerWrap) {
  const fs::SessionFiles files = fs::locate(session_dir(GetParam()));
  ASSERT_TRUE(files.truth_csv);
  const fastrack::config::Station station = fastrack::config::load_station(files.station);
  fs::SessionImuStream imu(files.imu_log, {fastrack::gx2::wire_time_ns(43, station.imu.baud)});
  fs::TruthReader truth(*files.truth_csv);

  fastrack::ImuSample s;
  fs::TruthRow row;
  std::uint64_t n = 0;
  std::uint64_t first_ticks = 0;
  std::uint64_t last_ticks = 0;
  TimeNs last_t = 0;
  TimeNs max_lag = std::numeric_limits<TimeNs>::min();
  TimeNs min_lag = std::numeric_limits<TimeNs>::max();
  while (imu.next(s)) {
    ASSERT_TRUE(truth.next(row)) << "more samples than truth rows at sample " << n;
    if (n == 0) {
      first_ticks = s.device_ticks;
    } else {
      ASSERT_GT(s.device_ticks, last_ticks) << "sample " << n;
      ASSERT_GE(s.t, last_t) << "sample " << n;
    }
    ASSERT_EQ(s.seq, n);
    ASSERT_TRUE(s.has_mag);
    ASSERT_LE(s.t, s.arrival);
    // truth t is when the sample was taken; ours is the device time on the log clock.
    max_lag = std::max(max_lag, s.t - row.t);
    min_lag = std::min(min_lag, s.t - row.t);
    last_ticks = s.device_ticks;
    last_t = s.t;
    ++n;
  }
  EXPECT_FALSE(truth.next(row)) << "more truth rows than samples";
  EXPECT_EQ(n + 1, truth.line()); // header + one row per sample

  const auto& c = imu.counters();
  EXPECT_EQ(c.packets, n);
  EXPECT_EQ(c.checksum_errors, 0U);
  EXPECT_EQ(c.resyncs, 0U);
  EXPECT_EQ(c.bytes_skipped, 0U);
  EXPECT_EQ(imu.pending_bytes(), 0U);
  EXPECT_EQ(imu.other_replies(), 0U);
  // The GX2 timer starts 60 s before its wrap (data/README.md): we must be past 2^32.
  EXPECT_LT(first_ticks, 1ULL << 32U);
  EXPECT_GT(last_ticks, 1ULL << 32U);
  // Session length from the device timer agrees with the rate (285.714 Hz).
  const double span_s =
      static_cast<double>(last_ticks - first_ticks) / fastrack::gx2::kTicksPerSecond;
  EXPECT_NEAR(span_s * 285.714 + 1.0, static_cast<double>(n), 2.0);
  // The arrival was later than the truth's instant by the 43-byte wire time plus jitter;
  // the DeviceClock recovers the instant itself (to well under one µs here).
  EXPECT_LT(std::max(std::abs(max_lag), std::abs(min_lag)), 10'000);
  std::cout << GetParam() << ": samples " << n << ", packets " << c.packets << ", checksum errors "
            << c.checksum_errors << ", resyncs " << c.resyncs << ", bytes skipped "
            << c.bytes_skipped << ", t - truth.t in [" << min_lag << ", " << max_lag
            << "] ns, device span " << span_s << " s\n";
}

TEST_P(BroadSession, BalancerPositionsAgreeWithTruth) {
  const fs::SessionFiles files = fs::locate(session_dir(GetParam()));
  ASSERT_TRUE(files.truth_csv);
  const fastrack::config::Station station = fastrack::config::load_station(files.station);
  fs::SessionPositionStream positions(files.can_log, fs::balancer_geometry(station));
  fs::TruthReader truth(*files.truth_csv);

  // Positions are at SYNC times (100 Hz), truth rows at IMU sample times (285.7 Hz):
  // compare with truth interpolated linearly between the two rows around the SYNC.
  fs::TruthRow before;
  fs::TruthRow after;
  bool have_before = false;
  bool have_after = truth.next(after);
  fastrack::PositionSample p;
  std::uint64_t n = 0;
  std::uint64_t compared = 0;
  std::uint64_t invalid = 0;
  double max_error = 0.0;
  double sum_error = 0.0;
  while (positions.next(p)) {
    ++n;
    invalid += p.valid ? 0U : 1U;
    while (have_after && after.t < p.t) {
      before = after;
      have_before = true;
      have_after = truth.next(after);
    }
    if (!have_before || !have_after || !before.position || !after.position) {
      continue; // optical tracking lost there: truth unknown
    }
    const double span = static_cast<double>(after.t - before.t);
    const double w = span > 0 ? static_cast<double>(p.t - before.t) / span : 0.0;
    const fastrack::Vec3 ref = (1.0 - w) * *before.position + w * *after.position;
    const double e = (p.p - ref).norm();
    max_error = std::max(max_error, e);
    sum_error += e;
    ++compared;
  }
  const auto& c = positions.assembler().counters();
  EXPECT_EQ(c.positions, n);
  EXPECT_EQ(c.orphan_tpdos, 0U);
  EXPECT_EQ(invalid, 0U);
  EXPECT_GT(n, c.syncs * 9 / 10);
  EXPECT_GT(compared, n * 9 / 10);
  EXPECT_LT(max_error, 0.5e-3);
  EXPECT_TRUE(positions.assembler().all_booted());
  std::cout << GetParam() << ": syncs " << c.syncs << ", positions " << n << ", SYNCs without TPDO "
            << c.incomplete_cycles << ", compared " << compared << ", max |p - truth| "
            << max_error * 1e3 << " mm, mean "
            << (compared ? sum_error / static_cast<double>(compared) * 1e3 : 0.0) << " mm\n";
}

INSTANTIATE_TEST_SUITE_P(Broad, BroadSession,
                         ::testing::Values("01_undisturbed_slow_rotation_A",
                                           "15_undisturbed_fast_translation_A"));
