// The driver against `fastrack toolsim` over Modbus RTU on a socat pty pair: the same bolt
// cycle on a serial line (19200 8N1, unit 1).
#include "event_log.hpp"
#include "toolsim_process.hpp"

#include <fastrack/toolctl/tool_controller.hpp>

#include <gtest/gtest.h>

#include <csignal>
#include <sys/wait.h>

namespace fastrack::toolctl {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::EventLog;
using testing::eventually;
using testing::json_field;
using testing::TempDir;
using testing::ToolsimProcess;

TEST(ToolctlRtu, BoltCycleOverAPtyPair) {
  TempDir dir;
  const auto station_end = dir.path() / "station-tty";
  const auto tool_end = dir.path() / "tool-tty";
  ChildProcess socat({"/usr/bin/socat", "-d", "-d", "pty,raw,echo=0,link=" + station_end.string(),
                      "pty,raw,echo=0,link=" + tool_end.string()},
                     dir.path() / "socat.err");
  ASSERT_TRUE(eventually(
      [&] { return std::filesystem::exists(station_end) && std::filesystem::exists(tool_end); },
      10s))
      << "socat made no pty pair";

  ToolsimProcess sim(dir, "rtu:" + tool_end.string() + "?baud=19200&parity=N&unit=1",
                     {"--rundown-ms", "100"});
  ASSERT_FALSE(sim.endpoint().empty());

  ToolControllerParams params;
  params.endpoint = "rtu:" + station_end.string() + "?baud=19200&parity=N&unit=1";
  // 19200 baud: a 13-register reply is 31 bytes, about 16 ms on a real line.
  params.response_timeout_ms = 200.0;
  EventLog events;
  ToolController driver(params);
  driver.set_event_handler(events.handler());
  driver.start();
  ASSERT_TRUE(events.wait_for<ToolLinkUp>(10s));

  ToolCommand command;
  command.enable = true;
  command.bolt = 5;
  command.sequence_index = 4;
  command.pset = 11;
  command.torque_cnm = 4200;
  driver.post(command);
  ASSERT_TRUE(events.wait_for<ToolEnableSent>(10s, [](const auto& e) { return e.enable; }));
  EXPECT_EQ(sim.status("pset_active"), "11");
  EXPECT_EQ(sim.status("torque_target_cnm"), "4200");
  ASSERT_EQ(json_field(sim.control("attempt ok"), "ran"), "true");

  const auto result = events.wait_for<ToolResult>(10s);
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->ok);
  EXPECT_EQ(result->bolt, 5);
  EXPECT_EQ(result->final_torque_cnm, 4200);
  EXPECT_EQ(result->result_pset, 11);
  EXPECT_TRUE(eventually([&] { return sim.status("result_pending") == "false"; }, 5s));
  EXPECT_EQ(sim.status("enabled"), "false");
  const int watchdog = std::stoi(sim.status("watchdog"));
  EXPECT_TRUE(eventually([&] { return std::stoi(sim.status("watchdog")) > watchdog; }, 5s));
  driver.stop();
  EXPECT_EQ(sim.log_lines("rundown").size(), 1U);
  sim.process().signal(SIGTERM);
  const auto exit = sim.process().wait(10s);
  ASSERT_TRUE(exit);
  EXPECT_TRUE(WIFEXITED(*exit) && WEXITSTATUS(*exit) == 0);
}

} // namespace
} // namespace fastrack::toolctl
