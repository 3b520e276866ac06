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

// How long before the trigger is pulled the sensor stops: the tool has been enabled on
// the approach for longer than this (the scenario's slow approach), and the rundown is
// not running yet.
constexpr double kBeforePull = 0.15;

struct EnableDrop {
  double fault_wall = 0.0;
  bool enabled_at_fault = false;
  std::optional<double> off_after_s; ///< first enable-off after the fault, s
};

EnableDrop measure(StationStack& stack, const std::string& kind, int attempt) {
  const TruthAttempt& a = stack.attempts().at(static_cast<std::size_t>(attempt - 1));
  EXPECT_TRUE(a.recorded.expect_enable);
  const double at = a.start_s - kBeforePull;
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

// The heartbeat timeout (300 ms) is longer than the time from the fault to the pull, so
// the operator's rundown may start before the loss is known; it is not cut (policy), and
// the tool must be off as soon as it ends. What is measured: the fault to stationd's
// balancer fault in the journal (≤ heartbeat timeout + 100 ms), and the enable drop at the
// tool controller, right then or at the end of a rundown that was already running.
TEST(E2eSensorFault, HeartbeatLossDisablesTheToolWithinTheHeartbeatTimeout) {
  StationStack stack("slow_approach.toml", 4);
  const double limit_s = stack.station().balancer.heartbeat_timeout_ms / 1e3 + 0.100;
  const EnableDrop drop = measure(stack, "heartbeat-stop", 2);
  ASSERT_TRUE(drop.enabled_at_fault)
      << "precondition: the tool is enabled at B4 " << kBeforePull << " s before the pull";
  ASSERT_TRUE(drop.off_after_s) << "enable never dropped after the heartbeats stopped";
  std::optional<double> detected_s;
  for (const auto& e : stack.journal_events()) {
    const double t = static_cast<double>(e.time) / 1e9 - drop.fault_wall;
    if (e.kind == "Fault" && e.message.find("balancer") != std::string::npos && t >= 0.0) {
      detected_s = t;
      break;
    }
  }
  ASSERT_TRUE(detected_s) << "no balancer Fault in the journal after the heartbeats stopped";
  // A rundown that ended between the fault and the drop: the drop may wait for its end.
  std::optional<double> rundown_end_s;
  for (const JsonLine& r : stack.tool_events("rundown")) {
    const double t = wall_of(r) - drop.fault_wall;
    if (t >= 0.0 && t <= *drop.off_after_s + 0.001) {
      rundown_end_s = t;
    }
  }
  std::printf("heartbeat-stop -> balancer fault journalled after %.1f ms (limit %.0f ms); "
              "enable off at the tool controller after %.1f ms%s\n",
              *detected_s * 1e3, limit_s * 1e3, *drop.off_after_s * 1e3,
              rundown_end_s ? " (a rundown under way when the fault came was let finish)" : "");
  ::testing::Test::RecordProperty("heartbeat_stop_to_fault_ms", std::to_string(*detected_s * 1e3));
  ::testing::Test::RecordProperty("heartbeat_stop_to_enable_off_ms",
                                  std::to_string(*drop.off_after_s * 1e3));
  EXPECT_LE(*detected_s, limit_s);
  if (rundown_end_s) {
    EXPECT_LE(*drop.off_after_s - *rundown_end_s, 0.100) << "off when the rundown ended";
    // The replay's tool controller runs a rundown for 300 ms (ToolSimulatorParams default).
    EXPECT_LE(*rundown_end_s - 0.3, *detected_s) << "the rundown started before the loss was known";
  } else {
    EXPECT_LE(*drop.off_after_s, limit_s);
  }
}

} // namespace
} // namespace fastrack::e2e
