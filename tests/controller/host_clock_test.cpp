// The host clock's time scale (stationd --time-scale): brackets against the
// steady clock, no wall-clock limits.
#include <fastrack/core/host_clock.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace fastrack {
namespace {

TimeNs steady() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class ControllerHostClock : public ::testing::Test {
protected:
  void TearDown() override { host_clock::set_time_scale(1.0); }
};

TEST_F(ControllerHostClock, RunsWithTheSteadyClockAtScaleOne) {
  ASSERT_EQ(host_clock::time_scale(), 1.0);
  // host − steady is one constant: the offset brackets of two reads overlap.
  const TimeNs s0 = steady();
  const TimeNs h0 = host_clock::now();
  const TimeNs s1 = steady();
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const TimeNs s2 = steady();
  const TimeNs h1 = host_clock::now();
  const TimeNs s3 = steady();
  EXPECT_LE(std::max(h0 - s1, h1 - s3), std::min(h0 - s0, h1 - s2));
}

TEST_F(ControllerHostClock, RunsScaleTimesTheSteadyClockAndStaysContinuous) {
  const TimeNs h0 = host_clock::now();
  host_clock::set_time_scale(20.0);
  const TimeNs h1 = host_clock::now();
  EXPECT_GE(h1, h0); // re-anchored where it was: no step back
  const TimeNs s0 = steady();
  const TimeNs a = host_clock::now();
  const TimeNs s1 = steady();
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const TimeNs s2 = steady();
  const TimeNs b = host_clock::now();
  const TimeNs s3 = steady();
  // a was read in [s0, s1], b in [s2, s3]: 20 times those spans bound b − a.
  EXPECT_GE(b - a, 20 * (s2 - s1) - 2);
  EXPECT_LE(b - a, 20 * (s3 - s0) + 2);
  // Going back to x1 keeps it monotonic too.
  host_clock::set_time_scale(1.0);
  EXPECT_GE(host_clock::now(), b);
}

TEST_F(ControllerHostClock, ConvertsDeadlinesAndPeriodsToSteadyTime) {
  host_clock::set_time_scale(10.0);
  EXPECT_EQ(host_clock::to_real(1'000'000'000).count(), 100'000'000);
  // A deadline 1 s of session time ahead lies 100 ms of steady time ahead.
  const TimeNs s0 = steady();
  const TimeNs h = host_clock::now();
  const TimeNs s1 = steady();
  const TimeNs deadline = std::chrono::duration_cast<std::chrono::nanoseconds>(
                              host_clock::to_steady(h + 1'000'000'000).time_since_epoch())
                              .count();
  EXPECT_GE(deadline, s0 + 100'000'000 - 1);
  EXPECT_LE(deadline, s1 + 100'000'000 + 1);
}

TEST_F(ControllerHostClock, RejectsScalesThatAreNotPositiveNumbers) {
  EXPECT_THROW(host_clock::set_time_scale(0.0), std::invalid_argument);
  EXPECT_THROW(host_clock::set_time_scale(-2.0), std::invalid_argument);
  EXPECT_THROW(host_clock::set_time_scale(1e9), std::invalid_argument);
  EXPECT_EQ(host_clock::time_scale(), 1.0);
}

} // namespace
} // namespace fastrack
