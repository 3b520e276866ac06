// The driver against `fastrack toolsim` over loopback TCP: the per-bolt cycle of wire.md §3
// end to end, proven from both sides (driver events, the simulator's state and log).
#include "event_log.hpp"
#include "toolsim_process.hpp"

#include <fastrack/toolctl/tool_controller.hpp>

#include <boost/asio.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace fastrack::toolctl {
namespace {

using namespace std::chrono_literals;
using testing::EventLog;
using testing::eventually;
using testing::json_field;
using testing::TempDir;
using testing::ToolsimProcess;

ToolCommand bolt_command(bool enable, BoltIndex bolt, int sequence_index, int pset,
                         std::int32_t torque_cnm) {
  ToolCommand c;
  c.enable = enable;
  c.bolt = bolt;
  c.sequence_index = sequence_index;
  c.pset = pset;
  c.torque_cnm = torque_cnm;
  return c;
}

class ToolctlAgainstToolsim : public ::testing::Test {
protected:
  void start_driver() {
    ToolControllerParams params;
    params.endpoint = sim.endpoint();
    driver = std::make_unique<ToolController>(params);
    driver->set_event_handler(events.handler());
    driver->start();
    ASSERT_TRUE(events.wait_for<ToolLinkUp>(10s)) << "driver never connected to " << sim.endpoint();
  }
  void TearDown() override {
    if (driver) {
      driver->stop();
    }
  }

  TempDir dir;
  ToolsimProcess sim{dir, "tcp://127.0.0.1:0", {"--rundown-ms", "100"}};
  EventLog events;
  std::unique_ptr<ToolController> driver;
};

TEST_F(ToolctlAgainstToolsim, FullCycleWritesReadsBackEnablesAndAcknowledgesTheResult) {
  start_driver();
  driver->post(bolt_command(true, 2, 1, 7, 2550));

  const auto enabled = events.wait_for<ToolEnableSent>(10s, [](const auto& e) { return e.enable; });
  ASSERT_TRUE(enabled);
  EXPECT_EQ(enabled->pset, 7);
  EXPECT_EQ(enabled->bolt, 2);
  EXPECT_GT(enabled->posted_at, 0);
  EXPECT_GE(enabled->sent_at, enabled->posted_at);
  EXPECT_GE(enabled->confirmed_at, enabled->sent_at);
  std::printf("enable latency (post -> coil write sent): %.3f ms, reply after %.3f ms\n",
              static_cast<double>(enabled->sent_at - enabled->posted_at) / 1e6,
              static_cast<double>(enabled->confirmed_at - enabled->posted_at) / 1e6);

  // The controller side holds what the driver wrote, and the tool is enabled.
  const std::string status = sim.control("status");
  EXPECT_EQ(json_field(status, "enabled"), "true");
  EXPECT_EQ(json_field(status, "pset_active"), "7");
  EXPECT_EQ(json_field(status, "torque_target_cnm"), "2550");
  EXPECT_EQ(json_field(status, "bolt_index"), "1");

  EXPECT_EQ(json_field(sim.control("attempt ok"), "ran"), "true");
  const auto result = events.wait_for<ToolResult>(10s);
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->ok);
  EXPECT_EQ(result->bolt, 2);
  EXPECT_EQ(result->sequence_index, 1);
  EXPECT_EQ(result->result_seq, 1U);
  EXPECT_EQ(result->final_torque_cnm, 2550);
  EXPECT_EQ(result->final_angle_ddeg, 450);
  EXPECT_EQ(result->torque_status, 1);
  EXPECT_EQ(result->result_pset, 7);
  EXPECT_EQ(result->error_code, 0);

  // Enable went off before the result was reported; the result was acknowledged.
  std::size_t off_at = 0;
  std::size_t result_at = 0;
  events.wait_for<ToolResult>(
      0s, [](const auto&) { return true; }, 0, &result_at);
  const auto off_after_enable = events.wait_for<ToolEnableSent>(
      0s, [&](const auto& e) { return !e.enable && e.sent_at > enabled->sent_at; }, 0, &off_at);
  ASSERT_TRUE(off_after_enable);
  EXPECT_LT(off_at, result_at);
  EXPECT_TRUE(eventually([&] { return sim.status("result_pending") == "false"; }, 5s));
  EXPECT_EQ(sim.status("enabled"), "false");

  // The rundown ran exactly once, with what the driver wrote.
  const auto rundowns = sim.log_lines("rundown");
  ASSERT_EQ(rundowns.size(), 1U);
  EXPECT_EQ(json_field(rundowns[0], "bolt_index"), "1");
  EXPECT_EQ(json_field(rundowns[0], "pset"), "7");
  EXPECT_EQ(json_field(rundowns[0], "torque_target_cnm"), "2550");
  EXPECT_EQ(json_field(rundowns[0], "result"), "ok");
  EXPECT_EQ(json_field(rundowns[0], "final_torque_cnm"), "2550");
}

TEST_F(ToolctlAgainstToolsim, NokNeedsANewDecisionThenTheRetryRuns) {
  start_driver();
  const ToolCommand command = bolt_command(true, 4, 2, 3, 1800);
  driver->post(command);
  ASSERT_TRUE(events.wait_for<ToolEnableSent>(10s, [](const auto& e) { return e.enable; }));
  ASSERT_EQ(json_field(sim.control("attempt nok"), "ran"), "true");
  const auto nok = events.wait_for<ToolResult>(10s);
  ASSERT_TRUE(nok);
  EXPECT_FALSE(nok->ok);
  EXPECT_EQ(nok->torque_status, 0); // torque low
  EXPECT_EQ(nok->final_torque_cnm, 1800 * 8 / 10);

  // The same command again is not a new decision: the tool stays off, an attempt is refused.
  driver->post(command);
  EXPECT_TRUE(eventually([&] { return sim.status("result_pending") == "false"; }, 5s));
  EXPECT_EQ(json_field(sim.control("attempt ok"), "ran"), "false");
  EXPECT_EQ(sim.status("enabled"), "false");

  // The interlock decides again (off, then the same bolt): enable follows, the retry runs.
  auto off = command;
  off.enable = false;
  driver->post(off);
  const std::size_t mark = events.size();
  driver->post(command);
  ASSERT_TRUE(events.wait_for<ToolEnableSent>(
      10s, [](const auto& e) { return e.enable; }, mark));
  ASSERT_EQ(json_field(sim.control("attempt ok"), "ran"), "true");
  const auto ok = events.wait_for<ToolResult>(10s, [](const auto& r) { return r.ok; });
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->result_seq, 2U);
  EXPECT_EQ(ok->bolt, 4);

  const auto rundowns = sim.log_lines("rundown");
  ASSERT_EQ(rundowns.size(), 2U);
  EXPECT_EQ(json_field(rundowns[0], "result"), "nok");
  EXPECT_EQ(json_field(rundowns[1], "result"), "ok");
  const auto refused = sim.log_lines("refused");
  ASSERT_EQ(refused.size(), 1U);
  EXPECT_EQ(json_field(refused[0], "reason"), "not enabled");
}

TEST_F(ToolctlAgainstToolsim, PsetWrittenAheadButNoRundownWhileDisabled) {
  start_driver();
  driver->post(bolt_command(false, 1, 0, 5, 1200)); // next bolt known, tip not there yet
  EXPECT_TRUE(eventually([&] { return sim.status("pset_active") == "5"; }, 10s));
  EXPECT_EQ(json_field(sim.control("attempt ok"), "ran"), "false");
  EXPECT_EQ(sim.status("enabled"), "false");
  EXPECT_TRUE(sim.log_lines("rundown").empty());
  ASSERT_EQ(sim.log_lines("refused").size(), 1U);
  EXPECT_TRUE(events.all<ToolResult>().empty());
  EXPECT_TRUE(events.all<ToolEnableSent>().empty() || !events.all<ToolEnableSent>().back().enable);

  // The tip arrives: with the Pset already read back, enable is one coil write away.
  driver->post(bolt_command(true, 1, 0, 5, 1200));
  const auto enabled = events.wait_for<ToolEnableSent>(10s, [](const auto& e) { return e.enable; });
  ASSERT_TRUE(enabled);
  std::printf(
      "enable latency, Pset prepared ahead: %.3f ms to the coil write, %.3f ms to its reply\n",
      static_cast<double>(enabled->sent_at - enabled->posted_at) / 1e6,
      static_cast<double>(enabled->confirmed_at - enabled->posted_at) / 1e6);
  EXPECT_EQ(sim.status("enabled"), "true");
}

TEST_F(ToolctlAgainstToolsim, EventsAreConsumedOnTheCallersAsioLoop) {
  // stationd's shape: the driver's thread posts every event onto the io_context; the
  // handlers there decide and post the next command. Nothing blocks the loop on Modbus.
  boost::asio::io_context io;
  const auto loop_thread = std::this_thread::get_id();
  bool all_on_loop = true;
  bool commanded = false;
  std::optional<ToolResult> result;
  ToolControllerParams params;
  params.endpoint = sim.endpoint();
  driver = std::make_unique<ToolController>(params);
  driver->set_event_handler([&io, &all_on_loop, &commanded, &result, loop_thread,
                             this](ToolEvent e) {
    boost::asio::post(io, [&, loop_thread, e = std::move(e)] {
      all_on_loop = all_on_loop && std::this_thread::get_id() == loop_thread;
      if (const auto* status = std::get_if<ToolStatus>(&e); status && status->ready && !commanded) {
        commanded = true;
        driver->post(bolt_command(true, 8, 3, 4, 2000));
      } else if (const auto* sent = std::get_if<ToolEnableSent>(&e); sent && sent->enable) {
        sim.control("attempt ok");
      } else if (const auto* r = std::get_if<ToolResult>(&e)) {
        result = *r;
        io.stop();
      }
    });
  });
  auto guard = boost::asio::make_work_guard(io);
  driver->start();
  io.run_for(20s);
  driver->stop();
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->ok);
  EXPECT_EQ(result->bolt, 8);
  EXPECT_TRUE(all_on_loop);
}

TEST_F(ToolctlAgainstToolsim, WatchdogKeepsIncrementingAndStopDisablesTheTool) {
  start_driver();
  driver->post(bolt_command(true, 0, 0, 2, 900));
  ASSERT_TRUE(events.wait_for<ToolEnableSent>(10s, [](const auto& e) { return e.enable; }));
  const int first = std::stoi(sim.status("watchdog"));
  EXPECT_TRUE(eventually([&] { return std::stoi(sim.status("watchdog")) >= first + 3; }, 10s));
  EXPECT_TRUE(driver->fresh(ToolController::now(), 10'000'000'000));
  driver->stop();
  // stop() writes enable off itself; the controller's watchdog did not have to.
  EXPECT_EQ(sim.status("enabled"), "false");
  EXPECT_EQ(sim.status("watchdog_timeouts"), "0");
  EXPECT_FALSE(driver->link_up());
}

TEST_F(ToolctlAgainstToolsim, FrozenStationLosesEnableToTheControllersWatchdog) {
  // The station process hangs (SIGSTOP): its watchdog stops, the controller drops enable.
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t station = ::fork();
  ASSERT_GE(station, 0);
  if (station == 0) {
    ::close(ready[0]);
    ToolControllerParams params;
    params.endpoint = sim.endpoint();
    ToolController child(params);
    child.set_event_handler([fd = ready[1]](ToolEvent e) {
      if (const auto* s = std::get_if<ToolEnableSent>(&e); s != nullptr && s->enable) {
        [[maybe_unused]] const auto n = ::write(fd, "e", 1);
      }
    });
    child.start();
    child.post(bolt_command(true, 3, 0, 9, 3000));
    for (;;) {
      ::pause();
    }
  }
  ::close(ready[1]);
  struct Reaper {
    pid_t pid;
    ~Reaper() {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  } reaper{station};
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1) << "the station never enabled the tool";
  ::close(ready[0]);
  ASSERT_EQ(sim.status("enabled"), "true");

  ASSERT_EQ(::kill(station, SIGSTOP), 0);
  const auto frozen_at = std::chrono::steady_clock::now();
  ASSERT_TRUE(eventually([&] { return sim.status("enabled") == "false"; }, 10s));
  const auto dropped_after = std::chrono::steady_clock::now() - frozen_at;
  // The last watchdog write came at most one period (100 ms) before the freeze.
  EXPECT_GE(dropped_after, 900ms);
  std::printf("enable dropped %.0f ms after the station froze\n",
              std::chrono::duration<double, std::milli>(dropped_after).count());
  EXPECT_EQ(sim.status("watchdog_timeouts"), "1");
  EXPECT_EQ(sim.log_lines("watchdog_timeout").size(), 1U);
  EXPECT_EQ(json_field(sim.control("attempt ok"), "ran"), "false");
}

} // namespace
} // namespace fastrack::toolctl
