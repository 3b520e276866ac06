#include "enable_latency.hpp"

#include <gtest/gtest.h>

namespace fastrack::controller {
namespace {

constexpr TimeNs kMs = 1'000'000;

TEST(ControllerEnableLatency, TimesTheEnableFromTheDecidingImuPacket) {
  EnableLatency latency(16);
  latency.enable_decided(100 * kMs);
  const auto measured = latency.enable_sent(100 * kMs + 750'000);
  ASSERT_TRUE(measured.has_value());
  EXPECT_EQ(*measured, 750'000);
  const LatencySummary s = latency.summary();
  EXPECT_EQ(s.n, 1u);
  EXPECT_DOUBLE_EQ(s.median_ms, 0.75);
  EXPECT_DOUBLE_EQ(s.p99_ms, 0.75);
  EXPECT_DOUBLE_EQ(s.max_ms, 0.75);
}

TEST(ControllerEnableLatency, AnEnableWithdrawnBeforeTheRequestLeftIsNotMeasured) {
  EnableLatency latency(16);
  latency.enable_decided(10 * kMs);
  latency.disable_decided();
  // The driver's request for the withdrawn decision (or its own re-enable) comes later.
  EXPECT_FALSE(latency.enable_sent(50 * kMs).has_value());
  const LatencySummary s = latency.summary();
  EXPECT_EQ(s.n, 0u);
  EXPECT_EQ(s.unmatched, 1u);
}

TEST(ControllerEnableLatency, EnablesDecidedOnOtherInputsAreCountedApart) {
  EnableLatency latency(16);
  latency.enable_decided_other(); // e.g. the Pset readback completed the conditions
  EXPECT_FALSE(latency.enable_sent(5 * kMs).has_value());
  EXPECT_EQ(latency.summary().other, 1u);
  EXPECT_EQ(latency.summary().n, 0u);
  // One request answers one decision: a second report is not matched again.
  latency.enable_decided(7 * kMs);
  EXPECT_TRUE(latency.enable_sent(8 * kMs).has_value());
  EXPECT_FALSE(latency.enable_sent(9 * kMs).has_value());
  EXPECT_EQ(latency.summary().n, 1u);
}

TEST(ControllerEnableLatency, MedianAndNearestRankP99) {
  EnableLatency latency(256);
  // 1..100 ms in a scrambled order.
  for (int i = 0; i < 100; ++i) {
    const int v = (i * 37) % 100 + 1;
    latency.enable_decided(0);
    latency.enable_sent(v * kMs);
  }
  const LatencySummary s = latency.summary();
  EXPECT_EQ(s.n, 100u);
  EXPECT_EQ(s.window, 100u);
  EXPECT_DOUBLE_EQ(s.median_ms, 50.0); // lower median of 1..100
  EXPECT_DOUBLE_EQ(s.p99_ms, 99.0);    // ceil(0.99·100) = 99th value
  EXPECT_DOUBLE_EQ(s.max_ms, 100.0);
}

TEST(ControllerEnableLatency, KeepsOnlyTheLastCapacitySamples) {
  EnableLatency latency(8);
  for (int i = 1; i <= 20; ++i) {
    latency.enable_decided(0);
    latency.enable_sent(i * kMs);
  }
  const LatencySummary s = latency.summary();
  EXPECT_EQ(latency.capacity(), 8u);
  EXPECT_EQ(s.n, 20u);
  EXPECT_EQ(s.window, 8u);
  EXPECT_DOUBLE_EQ(s.max_ms, 20.0);
  EXPECT_DOUBLE_EQ(s.median_ms, 16.0); // window 13..20
}

TEST(ControllerEnableLatency, ReportsRealTimeUnderAReplayTimeScale) {
  // At x20 the host clock covers 20 ms while 1 ms passes.
  EnableLatency latency(4, 20.0);
  latency.enable_decided(0);
  const auto measured = latency.enable_sent(20 * kMs);
  ASSERT_TRUE(measured.has_value());
  EXPECT_EQ(*measured, kMs);
}

TEST(ControllerEnableLatency, RejectsAZeroCapacity) {
  EXPECT_THROW(EnableLatency(0), std::invalid_argument);
  EXPECT_THROW(EnableLatency(4, 0.0), std::invalid_argument);
}

} // namespace
} // namespace fastrack::controller
