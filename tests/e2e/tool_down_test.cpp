// E2e (d): the tool controller goes off the network for 2 s between two bolts → stationd
// reports the fault (journal Fault event, log), reconnects (link up again, FaultCleared),
// and the later correct attempts run — with no operator reset: a Modbus error clears by
// itself after a run of good exchanges (issue 12).
#include "station_stack.hpp"

#include <fastrack/journal/journal.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

namespace fastrack::e2e {
namespace {

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t pos = text.find(what); pos != std::string::npos;
       pos = text.find(what, pos + 1)) {
    ++n;
  }
  return n;
}

TEST(E2eToolDown, StationdReportsTheFaultReconnectsAndTheNextBoltRuns) {
  StationStack stack("slow_approach.toml", 5);
  const TruthAttempt& first = stack.attempts().at(0);
  const double down_at = first.end_s + 0.8; // in the idle pause after B1
  char fault[64];
  std::snprintf(fault, sizeof fault, "tool-down@%.3f+2.0", down_at);
  stack.start({fault});
  ASSERT_TRUE(stack.wait_replay(std::chrono::seconds(120)));
  EXPECT_EQ(stack.replay_exit_code(), 0);
  EXPECT_EQ(stack.stop_stationd(), 0);

  const auto faults = stack.tool_events("fault");
  ASSERT_EQ(faults.size(), 2U);
  const double down_wall = wall_of(faults[0]);
  const double up_wall = wall_of(faults[1]);
  const std::string log = stack.stationd_text();
  EXPECT_TRUE(count_of(log, "tool controller fault") >= 1 || count_of(log, "tool link stale") >= 2)
      << "stationd logs the lost link";
  EXPECT_GE(count_of(log, "tool controller: link up"), 2U) << "at start and after the return";

  std::optional<double> fault_wall;
  std::optional<double> cleared_wall;
  // Modbus errors during the run (the replay's end takes the controller away for good:
  // the error raised then is left out) and whether each cleared by itself.
  const auto attempt_lines = stack.tool_events("attempt");
  const double run_end = attempt_lines.empty() ? up_wall : wall_of(attempt_lines.back());
  int modbus_raised = 0;
  int modbus_cleared = 0;
  // The tool's own faults: the link gone stale, or a Modbus request that failed.
  const auto tool_fault = [](const journal::EventRecord& e) {
    return e.message.find("tool link stale") != std::string::npos ||
           e.message.find("tool link error") != std::string::npos;
  };
  for (const auto& e : stack.journal_events()) {
    const double t = static_cast<double>(e.time) / 1e9;
    if (!tool_fault(e)) {
      continue;
    }
    if (e.message.find("tool link error") != std::string::npos && t <= run_end) {
      modbus_raised += e.kind == "Fault" ? 1 : 0;
      modbus_cleared += e.kind == "FaultCleared" ? 1 : 0;
    }
    if (e.kind == "Fault" && t >= down_wall && !fault_wall) {
      fault_wall = t;
    } else if (e.kind == "FaultCleared" && fault_wall && t >= up_wall && !cleared_wall &&
               e.message.find("tool link stale") != std::string::npos) {
      cleared_wall = t;
    }
  }
  ASSERT_TRUE(fault_wall) << "no Fault event in the journal after the tool went down";
  ASSERT_TRUE(cleared_wall) << "no FaultCleared: tool link stale after the tool came back";
  EXPECT_EQ(modbus_cleared, modbus_raised) << "every tool link error cleared by itself, journalled";
  std::printf("tool-down -> Fault journalled after %.0f ms; tool back -> FaultCleared after "
              "%.0f ms\n",
              (*fault_wall - down_wall) * 1e3, (*cleared_wall - up_wall) * 1e3);
  ::testing::Test::RecordProperty("tool_down_to_fault_ms",
                                  std::to_string((*fault_wall - down_wall) * 1e3));
  ::testing::Test::RecordProperty("tool_up_to_fault_cleared_ms",
                                  std::to_string((*cleared_wall - up_wall) * 1e3));

  // The attempts after the tool came back: every correct one ran.
  const auto attempts = stack.tool_events("attempt");
  ASSERT_EQ(attempts.size(), stack.attempts().size());
  int later = 0;
  for (std::size_t i = 0; i < attempts.size(); ++i) {
    if (stack.attempts()[i].start_s > down_at + 2.0 && attempts[i].flag("expect_enable")) {
      ++later;
      EXPECT_TRUE(attempts[i].flag("ran")) << attempts[i].text;
    }
  }
  EXPECT_GE(later, 1) << "the scenario has a correct attempt after the tool came back";
}

} // namespace
} // namespace fastrack::e2e
