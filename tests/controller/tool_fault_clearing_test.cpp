// Issue 12: Modbus faults that clear by themselves, and those that do not. The driver
// talks to `fastrack toolsim` (its own process, Modbus TCP on loopback); its events go
// through the daemon's seam into the interlock, as in stationd.
//   - toolsim answers nothing for 300 ms: the Modbus error clears after 10 good exchanges;
//   - toolsim's PSET_ACTIVE does not follow PSET_SELECT: the mismatch stays latched.
#include "tool_event_adapter.hpp"
#include "toolsim_process.hpp"

#include <fastrack/core/host_clock.hpp>
#include <fastrack/interlock/interlock.hpp>
#include <fastrack/toolctl/tool_controller.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>
#include <span>
#include <thread>
#include <type_traits>

namespace fastrack::controller {
namespace {

using namespace std::chrono_literals;

config::Station one_bolt_station() {
  config::Station s;
  s.name = "fault-clearing";
  config::Bolt b;
  b.id = "B1";
  b.torque_nm = 12.0;
  b.pset = 3;
  s.bolts.push_back(b);
  s.sequence = {"B1"};
  return s;
}

/// The daemon's loop in small: driver events into the interlock, its command back out,
/// and the periodic link check with the driver's good-exchange count.
class Loop {
public:
  Loop(const std::string& endpoint, const config::Station& station)
      : interlock_(station) {
    toolctl::ToolControllerParams p;
    p.endpoint = endpoint;
    driver_ = std::make_unique<toolctl::ToolController>(p);
    driver_->set_event_handler([this](toolctl::ToolEvent e) {
      std::lock_guard lock(mutex_);
      inbox_.push_back(std::move(e));
    });
    driver_->start();
    take(interlock_.update_command(interlock::OperatorCommand::CycleStart, host_clock::now()));
  }
  ~Loop() { driver_->stop(); }

  /// Runs the loop until `done` holds or `timeout` passes; true if it held.
  template <class Done>
  bool run_until(Done done, std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      step();
      if (done()) {
        return true;
      }
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }

  bool has(interlock::FaultKind f) const {
    return (interlock_.status().faults & interlock::bit(f)) != 0;
  }
  const std::vector<interlock::Event>& events() const { return events_; }
  const std::vector<toolctl::ToolFault>& faults() const { return faults_; }
  std::uint64_t exchanges() const { return driver_->good_exchanges(); }
  bool pset_confirmed() const { return interlock_.status().pset_confirmed; }
  void reset() {
    take(interlock_.update_command(interlock::OperatorCommand::FaultReset, host_clock::now()));
  }

  /// The driver's exchange count when `kind` was cleared (recorded as it happened).
  std::optional<std::uint64_t> cleared_at;

private:
  void step() {
    std::deque<toolctl::ToolEvent> batch;
    {
      std::lock_guard lock(mutex_);
      batch.swap(inbox_);
    }
    for (const auto& event : batch) {
      std::visit(
          [this](const auto& e) {
            using T = std::decay_t<decltype(e)>;
            if constexpr (std::is_same_v<T, toolctl::ToolStatus>) {
              take(interlock_.update_tool_status(to_interlock(e)));
            } else if constexpr (std::is_same_v<T, toolctl::ToolPsetReadback>) {
              take(interlock_.update_pset_readback(to_interlock(e)));
            } else if constexpr (std::is_same_v<T, toolctl::ToolFault>) {
              faults_.push_back(e);
              take(e.config ? interlock_.update_config_error(e.t)
                            : interlock_.update_tool_error(e.t, e.error_number, e.good_exchanges));
            }
          },
          event);
    }
    const TimeNs now = host_clock::now();
    interlock::LinkTimes links{now, now, driver_->last_good_exchange(), driver_->good_exchanges()};
    if (!driver_->link_up() || links.tool == 0) {
      links.tool = interlock::kNever;
    }
    take(interlock_.update_links(now, links));
  }

  void take(std::span<const interlock::Event> events) {
    for (const auto& e : events) {
      events_.push_back(e);
      if (e.kind == interlock::EventKind::FaultCleared &&
          e.fault == interlock::FaultKind::ToolLinkError && !cleared_at) {
        cleared_at = driver_->good_exchanges();
      }
    }
    driver_->post(interlock_.command());
  }

  interlock::Interlock interlock_;
  std::unique_ptr<toolctl::ToolController> driver_;
  std::mutex mutex_;
  std::deque<toolctl::ToolEvent> inbox_;
  std::vector<interlock::Event> events_;
  std::vector<toolctl::ToolFault> faults_;
};

bool confirmed(const Loop& loop, std::size_t from = 0) {
  for (std::size_t i = from; i < loop.events().size(); ++i) {
    if (loop.events()[i].kind == interlock::EventKind::PsetConfirmed) {
      return true;
    }
  }
  return false;
}

TEST(ToolFaultClearing, ATimeoutBurstClearsItselfAfterTenGoodExchanges) {
  testing::TempDir dir;
  testing::ToolsimProcess sim(dir, "tcp://127.0.0.1:0");
  ASSERT_FALSE(sim.endpoint().empty());
  const config::Station station = one_bolt_station();
  ASSERT_EQ(station.interlock.modbus_clear_exchanges, 10);
  Loop loop(sim.endpoint(), station);
  ASSERT_TRUE(loop.run_until([&] { return confirmed(loop); }, 10s)) << "Pset never read back";

  EXPECT_NE(sim.control("silence 300").find("silence_ms"), std::string::npos);
  ASSERT_TRUE(loop.run_until([&] { return loop.has(interlock::FaultKind::ToolLinkError); }, 5s))
      << "a 300 ms silence must time the requests out";
  ASSERT_TRUE(loop.run_until([&] { return !loop.has(interlock::FaultKind::ToolLinkError); }, 10s))
      << "the Modbus error never cleared by itself";
  ASSERT_FALSE(loop.faults().empty());
  ASSERT_TRUE(loop.cleared_at);
  // Counted from the last error: exactly the configured run of good exchanges (the check
  // runs every 5 ms, while one poll is a few exchanges, so a little over is fine).
  const std::uint64_t run = *loop.cleared_at - loop.faults().back().good_exchanges;
  std::printf("Modbus error after a 300 ms silence: %zu driver faults, cleared after %llu good "
              "exchanges since the last one\n",
              loop.faults().size(), static_cast<unsigned long long>(run));
  EXPECT_GE(run, 10U);
  EXPECT_LE(run, 20U);
  // The error dropped the Pset confirmation; the registers are read back anew after the
  // reconnect (before or after the clearing) and the tool may be enabled again.
  std::size_t fault_at = 0;
  while (fault_at < loop.events().size() &&
         !(loop.events()[fault_at].kind == interlock::EventKind::Fault &&
           loop.events()[fault_at].fault == interlock::FaultKind::ToolLinkError)) {
    ++fault_at;
  }
  EXPECT_TRUE(loop.run_until([&] { return loop.pset_confirmed(); }, 5s));
  EXPECT_TRUE(confirmed(loop, fault_at)) << "a fresh readback after the error";
  EXPECT_FALSE(loop.has(interlock::FaultKind::ConfigMismatch));
}

TEST(ToolFaultClearing, APsetMismatchStaysLatchedUntilAReset) {
  testing::TempDir dir;
  testing::ToolsimProcess sim(dir, "tcp://127.0.0.1:0", {"--pset-offset", "1"});
  ASSERT_FALSE(sim.endpoint().empty());
  Loop loop(sim.endpoint(), one_bolt_station());
  ASSERT_TRUE(loop.run_until([&] { return loop.has(interlock::FaultKind::ConfigMismatch); }, 10s))
      << "PSET_ACTIVE ≠ PSET_SELECT must be a configuration fault";
  EXPECT_FALSE(loop.has(interlock::FaultKind::ToolLinkError));
  const std::uint64_t before = loop.exchanges();
  // Many good exchanges later (polls go on): still latched, never confirmed.
  loop.run_until([&] { return loop.exchanges() > before + 50; }, 10s);
  EXPECT_GT(loop.exchanges(), before + 50);
  EXPECT_TRUE(loop.has(interlock::FaultKind::ConfigMismatch));
  EXPECT_FALSE(confirmed(loop));
  loop.reset();
  EXPECT_FALSE(loop.has(interlock::FaultKind::ConfigMismatch)) << "the operator's reset clears it";
}

} // namespace
} // namespace fastrack::controller
