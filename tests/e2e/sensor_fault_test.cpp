// E2e (b, c): a sensor stream stops while the tool is enabled at the due bolt (before the
// operator pulls the trigger, so no rundown is under way: a rundown at the correct bolt
// is not cut by sensor faults) → the tool controller sees enable drop. Both times are
// this machine's wall clock, from the tool log's "fault" and "enable" lines.
#include "station_stack.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <optional>

namespace fastrack::e2e {
namespace {

// How long before the trigger is pulled the IMU stops: the tool has been enabled on
// the approach for longer than this (the scenario's slow approach), and the rundown is
// not running yet.
constexpr double kBeforePull = 0.15;
// The heartbeats stop earlier: the stream's last heartbeat is up to a producer period
// (100 ms) before the fault begins, and the tool must be off within 300 ms of it, before
// the pull (a rundown under way would be let finish). The tool is enabled at B4 ~0.6 s
// before the pull.
constexpr double kHeartbeatBeforePull = 0.45;

struct EnableDrop {
  double fault_wall = 0.0;
  std::optional<double> last_sent_wall; ///< heartbeat-stop: the last heartbeat sent
  bool enabled_at_fault = false;
  std::optional<double> off_after_s; ///< first enable-off after the fault, s
};

EnableDrop measure(StationStack& stack, const std::string& kind, int attempt,
                   double before_pull = kBeforePull) {
  const TruthAttempt& a = stack.attempts().at(static_cast<std::size_t>(attempt - 1));
  EXPECT_TRUE(a.recorded.expect_enable);
  const double at = a.start_s - before_pull;
  char fault[64];
  std::snprintf(fault, sizeof fault, "%s@%.3f+1.0", kind.c_str(), at);
  stack.start({fault});
  EXPECT_TRUE(stack.wait_replay(std::chrono::seconds(120)));
  EXPECT_EQ(stack.replay_exit_code(), 0);
  stack.stop_stationd();

  EnableDrop drop;
  const auto faults = stack.tool_events("fault");
  EXPECT_EQ(faults.size(), 2U) << "begin and end";
  if (faults.empty()) {
    return drop;
  }
  EXPECT_EQ(faults.front().at("kind"), kind);
  EXPECT_EQ(faults.front().at("phase"), "begin");
  drop.fault_wall = wall_of(faults.front());
  if (faults.front().has("last_sent")) {
    drop.last_sent_wall = faults.front().number("last_sent");
  }
  for (const JsonLine& e : stack.tool_events("enable")) {
    const double t = wall_of(e);
    if (t <= drop.fault_wall) {
      drop.enabled_at_fault = e.flag("on");
    } else if (!e.flag("on")) {
      drop.off_after_s = t - drop.fault_wall;
      break;
    }
  }
  return drop;
}

TEST(E2eSensorFault, ImuStopDisablesTheToolWithin100ms) {
  StationStack stack("slow_approach.toml", 3);
  const EnableDrop drop = measure(stack, "imu-stop", 1);
  ASSERT_TRUE(drop.enabled_at_fault)
      << "precondition: the tool is enabled at B1 " << kBeforePull << " s before the pull";
  ASSERT_TRUE(drop.off_after_s) << "enable never dropped after the IMU stopped";
  std::printf("imu-stop -> enable off at the tool controller: %.1f ms\n", *drop.off_after_s * 1e3);
  ::testing::Test::RecordProperty("imu_stop_to_enable_off_ms",
                                  std::to_string(*drop.off_after_s * 1e3));
  EXPECT_LE(*drop.off_after_s, 0.100); // issue 5: "the IMU stream stops → disabled within 100 ms"
}

// Issue 12: tool off ≤ 300 ms after the balancer's stream really stops, counted from the last
// heartbeat the encoders sent (the replay reports it), not from the consumer time: the
// consumer time (heartbeat_timeout_ms, 200 ms by default) plus the detection (the balancer's
// validity check, stationd's watchdog) and the enable write must fit in it. The journal's
// balancer fault is printed beside it.
TEST(E2eSensorFault, HeartbeatLossDisablesTheToolWithin300msOfTheLastHeartbeat) {
  StationStack stack("slow_approach.toml", 4);
  const EnableDrop drop = measure(stack, "heartbeat-stop", 2, kHeartbeatBeforePull);
  ASSERT_TRUE(drop.enabled_at_fault)
      << "precondition: the tool is enabled at B4 " << kHeartbeatBeforePull << " s before the pull";
  ASSERT_TRUE(drop.last_sent_wall) << "the replay did not say when the last heartbeat went out";
  ASSERT_TRUE(drop.off_after_s) << "enable never dropped after the heartbeats stopped";
  const double off_wall = drop.fault_wall + *drop.off_after_s;
  const double off_s = off_wall - *drop.last_sent_wall;
  std::optional<double> detected_s;
  for (const auto& e : stack.journal_events()) {
    const double t = static_cast<double>(e.time) / 1e9 - *drop.last_sent_wall;
    if (e.kind == "Fault" && e.message.find("balancer") != std::string::npos && t >= 0.0) {
      detected_s = t;
      break;
    }
  }
  ASSERT_TRUE(detected_s) << "no balancer Fault in the journal after the heartbeats stopped";
  // No rundown may have run between the fault and the drop: the drop is the fault's.
  for (const JsonLine& r : stack.tool_events("rundown")) {
    EXPECT_FALSE(wall_of(r) >= drop.fault_wall && wall_of(r) <= off_wall) << r.text;
  }
  std::printf("heartbeat-stop: last heartbeat %.1f ms before the fault; from it, balancer fault "
              "journalled after %.1f ms (consumer time %.0f ms), enable off at the tool "
              "controller after %.1f ms (bound 300)\n",
              (drop.fault_wall - *drop.last_sent_wall) * 1e3, *detected_s * 1e3,
              stack.station().balancer.heartbeat_timeout_ms, off_s * 1e3);
  ::testing::Test::RecordProperty("last_heartbeat_to_fault_ms", std::to_string(*detected_s * 1e3));
  ::testing::Test::RecordProperty("last_heartbeat_to_enable_off_ms", std::to_string(off_s * 1e3));
  EXPECT_LE(off_s, 0.300) << "issue 12: tool off within 300 ms of the balancer's last heartbeat";
}

} // namespace
} // namespace fastrack::e2e
