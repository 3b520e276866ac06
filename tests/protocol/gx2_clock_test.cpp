// Timer unwrapping, tick conversion, the device-to-host clock and ImuSample conversion.
#include <fastrack/protocol/gx2.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace gx2 = fastrack::gx2;
using fastrack::TimeNs;

TEST(Gx2Clock, UnwrapCrossesTheWrapAndNeverDecreases) {
  gx2::TimerUnwrapper u;
  EXPECT_EQ(u.unwrap(0xFFFFFFF0U), 0xFFFFFFF0ULL);
  EXPECT_EQ(u.unwrap(0xFFFFFFFFU), 0xFFFFFFFFULL);
  EXPECT_EQ(u.unwrap(0x00000010U), 0x100000010ULL);
  // Three more wraps in steps of a quarter of the range.
  std::uint64_t last = 0x100000010ULL;
  std::uint32_t raw = 0x10U;
  for (int i = 0; i < 12; ++i) {
    raw += 0x40000000U;
    const std::uint64_t v = u.unwrap(raw);
    EXPECT_EQ(v - last, 0x40000000ULL);
    last = v;
  }
  EXPECT_EQ(last >> 32U, 4U);
}

TEST(Gx2Clock, TicksToNanosecondsIsExact) {
  EXPECT_EQ(gx2::ticks_to_ns(gx2::kTicksPerSecond), 1'000'000'000);
  EXPECT_EQ(gx2::ticks_to_ns(196'608), 10'000'000); // 10 ms
  // 2^32 ticks = 218.453333... s, truncated to whole ns
  EXPECT_EQ(gx2::ticks_to_ns(1ULL << 32U), 218'453'333'333);
  // A week of ticks does not overflow.
  const std::uint64_t week = 7ULL * 86400ULL * gx2::kTicksPerSecond;
  EXPECT_EQ(gx2::ticks_to_ns(week), 7LL * 86400LL * 1'000'000'000LL);
}

TEST(Gx2Clock, DeviceClockTakesTheLeastDelayedPacket) {
  // Samples every 10 ms on the device; host clock = device clock + 5 s; each packet
  // arrives after 1 ms of wire time plus 0..3 ms of jitter, one of them with none.
  const TimeNs base = 5'000'000'000;
  const TimeNs wire = 1'000'000;
  gx2::DeviceClock clock(wire);
  std::mt19937 rng(3);
  std::uniform_int_distribution<TimeNs> jitter(0, 3'000'000);
  std::uint64_t ticks = 123'456;
  for (int i = 0; i < 500; ++i) {
    const TimeNs taken = gx2::ticks_to_ns(ticks) + base;
    const TimeNs arrival = taken + wire + (i == 250 ? 0 : jitter(rng));
    const TimeNs t = clock.map(ticks, arrival);
    EXPECT_LE(t, arrival - wire); // never after it could have been taken
    EXPECT_GE(t, taken);          // never before the true instant
    if (i >= 250) {
      EXPECT_EQ(t, taken); // once the undelayed packet was seen, exact
    }
    ticks += 196'608;
  }
  ASSERT_TRUE(clock.offset());
  EXPECT_EQ(*clock.offset(), base);
}

TEST(Gx2Clock, ToImuSampleConvertsUnits) {
  gx2::Gx2Sample s;
  s.command = gx2::AccelRateMag;
  s.accel_g = {0.0F, 0.5F, -1.0F};
  s.rate_rads = {0.25F, 0.0F, -2.0F};
  s.mag_gauss = {0.1F, 0.2F, 0.3F};
  const fastrack::ImuSample a = gx2::to_imu_sample(s, 99, 1000, 2000, 7);
  EXPECT_DOUBLE_EQ(a.accel.y(), 0.5 * 9.80665);
  EXPECT_DOUBLE_EQ(a.accel.z(), -9.80665);
  EXPECT_DOUBLE_EQ(a.gyro.z(), -2.0);
  EXPECT_TRUE(a.has_mag);
  EXPECT_NEAR(a.mag.z(), 0.3, 1e-7);
  EXPECT_EQ(a.t, 1000);
  EXPECT_EQ(a.arrival, 2000);
  EXPECT_EQ(a.device_ticks, 99U);
  EXPECT_EQ(a.seq, 7U);

  s.mag_gauss[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(gx2::to_imu_sample(s, 0, 0, 0, 0).has_mag);
  s.mag_gauss[1] = 0.2F;
  s.command = gx2::AccelRate;
  EXPECT_FALSE(gx2::to_imu_sample(s, 0, 0, 0, 0).has_mag);
}
