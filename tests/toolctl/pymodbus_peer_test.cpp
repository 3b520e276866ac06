// The driver against an independent peer: a pymodbus 3.0.0 TCP server (modbus_peer.py) with
// plain data blocks. What the driver writes is asserted at the addresses on the python side;
// what it reads is what python put there; a killed server is a fault, a returning one a
// reconnect.
#include "child_process.hpp"
#include "event_log.hpp"

#include <fastrack/toolctl/tool_controller.hpp>

#include <gtest/gtest.h>

#include <cerrno>
#include <csignal>
#include <regex>

namespace fastrack::toolctl {
namespace {

using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::EventLog;
using testing::eventually;
using testing::TempDir;

/// One write a client made, as the peer recorded it.
struct PeerWrite {
  std::string table;
  int address;
  std::vector<int> values;
  bool operator==(const PeerWrite&) const = default;
};

std::ostream& operator<<(std::ostream& out, const PeerWrite& w) {
  out << w.table << "[" << w.address << "]=";
  for (int v : w.values) {
    out << v << " ";
  }
  return out;
}

struct PeerDump {
  std::map<std::string, std::vector<int>> tables;
  std::vector<PeerWrite> writes;
};

std::vector<int> parse_ints(const std::string& text) {
  std::vector<int> out;
  const std::regex number("-?\\d+");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number);
       it != std::sregex_iterator(); ++it) {
    out.push_back(std::stoi(it->str()));
  }
  return out;
}

class PythonPeer {
public:
  PythonPeer(const TempDir& dir, int port)
      : process_({"/usr/bin/python3", TOOLCTL_PEER_SCRIPT, std::to_string(port)},
                 dir.path() / "peer.err") {
    const auto line = process_.read_line(30s);
    ready_ = line && *line == "ready " + std::to_string(port);
    EXPECT_TRUE(ready_) << "pymodbus peer did not start: " << line.value_or("(nothing)");
  }
  bool ready() const { return ready_; }
  ChildProcess& process() { return process_; }

  void set(const std::string& table, int address, const std::vector<int>& values) {
    std::string line = "set " + table + " " + std::to_string(address);
    for (int v : values) {
      line += " " + std::to_string(v);
    }
    process_.write_line(line);
    EXPECT_EQ(process_.read_line(10s).value_or(""), "{\"ok\": true}");
  }

  PeerDump dump() {
    process_.write_line("dump");
    const std::string line = process_.read_line(10s).value_or("");
    PeerDump d;
    for (const char* table : {"co", "di", "hr", "ir"}) {
      const std::regex re(std::string("\"") + table + "\": \\[([^\\]]*)\\]");
      std::smatch m;
      if (std::regex_search(line, m, re)) {
        d.tables[table] = parse_ints(m[1].str());
      }
    }
    const std::regex write("\\[\"(co|di|hr|ir)\", (\\d+), \\[([^\\]]*)\\]\\]");
    for (auto it = std::sregex_iterator(line.begin(), line.end(), write);
         it != std::sregex_iterator(); ++it) {
      d.writes.push_back({(*it)[1].str(), std::stoi((*it)[2].str()), parse_ints((*it)[3].str())});
    }
    return d;
  }

private:
  ChildProcess process_;
  bool ready_ = false;
};

/// A map with every address moved away from the generic profile.
config::ModbusMap moved_map() {
  config::ModbusMap m;
  m.coil_tool_enable = 10;
  m.coil_result_ack = 11;
  m.coil_fault_reset = 12;
  m.discrete_base = 20;
  m.hr_pset_select = 20;
  m.hr_torque_target = 21;
  m.hr_bolt_index = 23;
  m.hr_watchdog = 30;
  m.ir_status_word = 40;
  m.ir_pset_active = 41;
  m.ir_result_seq = 42;
  m.ir_result = 50;
  m.ir_torque_status = 51;
  m.ir_angle_status = 52;
  m.ir_final_torque = 53;
  m.ir_final_angle = 55;
  m.ir_result_pset = 57;
  m.ir_error_code = 58;
  return m;
}

std::ptrdiff_t find_write(const std::vector<PeerWrite>& writes, const PeerWrite& w,
                          std::ptrdiff_t from = 0) {
  for (auto i = from; i < static_cast<std::ptrdiff_t>(writes.size()); ++i) {
    if (writes[static_cast<std::size_t>(i)] == w) {
      return i;
    }
  }
  return -1;
}

TEST(ToolctlPymodbus, OverriddenMapIsWrittenAndReadAtTheRightAddresses) {
  TempDir dir;
  const int port = testing::free_tcp_port();
  PythonPeer peer(dir, port);
  ASSERT_TRUE(peer.ready());
  peer.set("ir", 40, {1}); // STATUS_WORD: READY

  ToolControllerParams params;
  params.endpoint = "tcp://127.0.0.1:" + std::to_string(port);
  params.map = moved_map();
  params.pset_readback_timeout_ms = 200.0;
  EventLog events;
  ToolController driver(params);
  driver.set_event_handler(events.handler());
  driver.start();
  ASSERT_TRUE(events.wait_for<ToolLinkUp>(10s));

  ToolCommand command;
  command.enable = true;
  command.bolt = 6;
  command.sequence_index = 2;
  command.pset = 12;
  command.torque_cnm = 70000; // 700 N·m: needs the high word (1, 4464)
  driver.post(command);

  // Written where the station file says, high word first.
  ASSERT_TRUE(eventually(
      [&] {
        const auto hr = peer.dump().tables["hr"];
        return hr.size() > 23 && hr[20] == 12 && hr[21] == 1 && hr[22] == 4464 && hr[23] == 2;
      },
      10s));
  // PSET_ACTIVE still reads 0: the readback fails, a fault names it, the tool stays off.
  const auto mismatch = events.wait_for<ToolFault>(
      10s, [](const auto& f) { return f.what.find("PSET_ACTIVE") != std::string::npos; });
  ASSERT_TRUE(mismatch);
  EXPECT_NE(mismatch->what.find("expected Pset 12"), std::string::npos) << mismatch->what;
  EXPECT_FALSE(mismatch->link_lost);
  EXPECT_EQ(find_write(peer.dump().writes, {"co", 10, {1}}), -1) << "enabled without readback";

  // The controller activates the Pset: only now the enable coil goes on.
  peer.set("ir", 41, {12});
  ASSERT_TRUE(events.wait_for<ToolEnableSent>(10s, [](const auto& e) { return e.enable; }));
  PeerDump d = peer.dump();
  const auto pset_at = find_write(d.writes, {"hr", 20, {12}});
  const auto torque_at = find_write(d.writes, {"hr", 21, {1, 4464}});
  const auto bolt_at = find_write(d.writes, {"hr", 23, {2}});
  const auto enable_at = find_write(d.writes, {"co", 10, {1}});
  ASSERT_GE(pset_at, 0);
  ASSERT_GE(torque_at, 0);
  ASSERT_GE(bolt_at, 0);
  ASSERT_GE(enable_at, 0);
  EXPECT_GE(find_write(d.writes, {"co", 10, {0}}), 0); // enable off came first
  EXPECT_LT(find_write(d.writes, {"co", 10, {0}}), pset_at);
  EXPECT_LT(pset_at, enable_at);
  EXPECT_LT(torque_at, enable_at);
  EXPECT_LT(bolt_at, enable_at);
  EXPECT_EQ(d.tables["co"][10], 1);

  // The watchdog register at its moved address keeps counting.
  const int watchdog = d.tables["hr"][30];
  EXPECT_TRUE(eventually([&] { return peer.dump().tables["hr"][30] >= watchdog + 2; }, 10s));

  // A result appears: FINAL_TORQUE -2 (0xFFFF 0xFFFE) checks the sign, RESULT_SEQ 0x00010000
  // the high word of a u32.
  peer.set("ir", 50, {0, 0, 2, 0xFFFF, 0xFFFE, 0, 1234, 12, 77});
  peer.set("ir", 42, {1, 0});
  const auto result = events.wait_for<ToolResult>(10s);
  ASSERT_TRUE(result);
  EXPECT_EQ(result->result_seq, 0x00010000U);
  EXPECT_FALSE(result->ok);
  EXPECT_EQ(result->torque_status, 0);
  EXPECT_EQ(result->angle_status, 2);
  EXPECT_EQ(result->final_torque_cnm, -2);
  EXPECT_EQ(result->final_angle_ddeg, 1234);
  EXPECT_EQ(result->result_pset, 12);
  EXPECT_EQ(result->error_code, 77);
  EXPECT_EQ(result->bolt, 6);

  // On the peer: enable off, then the RESULT_ACK pulse (1 then 0) at coil 11.
  d = peer.dump();
  const auto off_at = find_write(d.writes, {"co", 10, {0}}, enable_at);
  const auto ack_on = find_write(d.writes, {"co", 11, {1}});
  const auto ack_off = find_write(d.writes, {"co", 11, {0}});
  ASSERT_GE(off_at, 0);
  ASSERT_GE(ack_on, 0);
  EXPECT_LT(off_at, ack_on);
  EXPECT_LT(ack_on, ack_off);
  EXPECT_EQ(d.tables["co"][10], 0);
  EXPECT_EQ(d.tables["co"][11], 0);
  // Nothing was ever written at the generic addresses.
  for (const PeerWrite& w : d.writes) {
    EXPECT_TRUE((w.table == "co" && w.address >= 10 && w.address <= 12) ||
                (w.table == "hr" && w.address >= 20 && w.address <= 30))
        << w;
  }
  driver.stop();
}

TEST(ToolctlPymodbus, KilledServerIsAFaultWithinHalfASecondAndTheLinkComesBack) {
  TempDir dir;
  const int port = testing::free_tcp_port();
  auto peer = std::make_unique<PythonPeer>(dir, port);
  ASSERT_TRUE(peer->ready());
  peer->set("ir", 0, {1});

  ToolControllerParams params;
  params.endpoint = "tcp://127.0.0.1:" + std::to_string(port);
  EventLog events;
  ToolController driver(params);
  driver.set_event_handler(events.handler());
  driver.start();
  ASSERT_TRUE(events.wait_for<ToolLinkUp>(10s));
  ASSERT_TRUE(eventually([&] { return driver.fresh(ToolController::now(), 500'000'000); }, 5s));

  const std::size_t mark = events.size();
  const TimeNs killed_at = ToolController::now();
  peer->process().kill();
  const auto fault = events.wait_for<ToolFault>(
      10s, [](const auto& f) { return f.link_lost; }, mark);
  ASSERT_TRUE(fault);
  // The driver's own detection: from its last good exchange to the fault, ≤ 500 ms (the
  // issue's requirement; the poll period and response timeout make it ~20–120 ms).
  EXPECT_LE(fault->t - fault->last_good, 500'000'000) << fault->what;
  EXPECT_GT(fault->error_number, 0);
  EXPECT_NE(fault->what.find("127.0.0.1:" + std::to_string(port)), std::string::npos);
  std::printf(
      "fault: %s\n  detected %.1f ms after the kill, %.1f ms after the last good exchange\n",
      fault->what.c_str(), static_cast<double>(fault->t - killed_at) / 1e6,
      static_cast<double>(fault->t - fault->last_good) / 1e6);
  EXPECT_FALSE(driver.fresh(ToolController::now(), 500'000'000));
  // While the server is away every reconnect attempt fails with libmodbus' text.
  EXPECT_TRUE(events.wait_for<ToolFault>(
      10s, [](const auto& f) { return f.what.find("connect to") != std::string::npos; }, mark));

  const std::size_t before_return = events.size();
  peer = std::make_unique<PythonPeer>(dir, port);
  ASSERT_TRUE(peer->ready());
  const TimeNs back_at = ToolController::now();
  const auto up = events.wait_for<ToolLinkUp>(
      10s, [](const auto&) { return true; }, before_return);
  ASSERT_TRUE(up);
  std::printf("reconnected %.1f ms after the server was back (after %d attempts)\n",
              static_cast<double>(up->t - back_at) / 1e6, up->connect_attempts);
  EXPECT_TRUE(eventually([&] { return driver.fresh(ToolController::now(), 500'000'000); }, 5s));
  // The new link starts fail-safe: enable written off on the new server.
  EXPECT_TRUE(eventually(
      [&] {
        const auto d = peer->dump();
        return find_write(d.writes, {"co", 0, {0}}) >= 0;
      },
      5s));
  driver.stop();
}

TEST(ToolctlPymodbus, ServerThatStopsAnsweringTimesOutIntoAFault) {
  // The peer hangs (SIGSTOP): TCP stays up, replies stop; the response timeout decides.
  TempDir dir;
  const int port = testing::free_tcp_port();
  PythonPeer peer(dir, port);
  ASSERT_TRUE(peer.ready());
  ToolControllerParams params;
  params.endpoint = "tcp://127.0.0.1:" + std::to_string(port);
  EventLog events;
  ToolController driver(params);
  driver.set_event_handler(events.handler());
  driver.start();
  ASSERT_TRUE(events.wait_for<ToolLinkUp>(10s));
  const std::size_t mark = events.size();
  peer.process().signal(SIGSTOP);
  const TimeNs frozen_at = ToolController::now();
  const auto fault = events.wait_for<ToolFault>(
      10s, [](const auto& f) { return f.link_lost; }, mark);
  peer.process().signal(SIGCONT);
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->error_number, ETIMEDOUT) << fault->what;
  EXPECT_LE(fault->t - fault->last_good, 500'000'000) << fault->what;
  std::printf("fault: %s\n  detected %.1f ms after the freeze, %.1f ms after the last good "
              "exchange\n",
              fault->what.c_str(), static_cast<double>(fault->t - frozen_at) / 1e6,
              static_cast<double>(fault->t - fault->last_good) / 1e6);
  driver.stop();
}

} // namespace
} // namespace fastrack::toolctl
