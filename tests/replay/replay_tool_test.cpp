// `fastrack replay --tool` and `--fault` as a user drives them: the virtual tool
// controller's rundowns end OK or NOK as the session's scenario.toml says, every attempt
// gets its summary line, every change of TOOL_ENABLE is logged, and faults begin and end
// on the replay clock (tool-down: the controller really leaves the network).
#include "devices_testkit.hpp"

#include <fastrack/balancer/can_endpoint.hpp>
#include <fastrack/config/station.hpp>
#include <fastrack/replay/fault_plan.hpp>
#include <fastrack/replay/tool_attempts.hpp>
#include <fastrack/testsupport/free_port.hpp>

#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <regex>
#include <thread>

namespace fastrack {
namespace {

using namespace std::chrono_literals;

// B1 NOK, B1 again (the retry, OK), B5 while B4 is due (nothing may run there).
constexpr const char* kScenario = R"toml(
station = "@STATION@"
[operator]
holder_start_s = 1.0
holder_end_s = 0.5
rundown_s = [0.8, 0.8]
[[step]]
action = "fasten"
bolt = "B1"
result = "nok"
[[step]]
action = "fasten"
bolt = "B1"
[[step]]
action = "attempt"
bolt = "B5"
duration = 0.8
)toml";

std::filesystem::path simulated_session(const testkit::TempDir& dir) {
  std::string text = kScenario;
  const std::string station =
      (std::filesystem::path(FASTRACK_SOURCE_DIR) / "config/stations/thesis_testbed.toml").string();
  text.replace(text.find("@STATION@"), 9, station);
  std::ofstream(dir / "scenario.toml") << text;
  testkit::ChildProcess sim({"simulate", "--scenario", (dir / "scenario.toml").string(), "--seed",
                             "2", "--out", (dir / "session").string()},
                            dir / "sim.out", dir / "sim.err");
  EXPECT_EQ(sim.wait(), 0) << sim.stderr_text();
  return dir / "session";
}

std::vector<std::string> lines_with(const std::filesystem::path& file, const std::string& what) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    if (line.find(what) != std::string::npos) {
      out.push_back(line);
    }
  }
  return out;
}

TEST(ReplayFaultPlan, ParsesKindTimeAndDuration) {
  const auto a = replay::parse_fault("imu-stop@12.5+2");
  EXPECT_EQ(a.kind, replay::FaultKind::ImuStop);
  EXPECT_DOUBLE_EQ(a.at_s, 12.5);
  ASSERT_TRUE(a.duration);
  EXPECT_DOUBLE_EQ(*a.duration, 2.0);
  const auto b = replay::parse_fault("heartbeat-stop:0x12@3");
  EXPECT_EQ(b.kind, replay::FaultKind::HeartbeatStop);
  EXPECT_EQ(b.node, 0x12);
  EXPECT_FALSE(b.duration);
  EXPECT_FALSE(replay::parse_fault("heartbeat-stop@3").node);
  EXPECT_EQ(replay::parse_fault("tpdo-stop@0").kind, replay::FaultKind::TpdoStop);
  EXPECT_EQ(replay::parse_fault("tool-down@1+0.5").kind, replay::FaultKind::ToolDown);
}

TEST(ReplayFaultPlan, ErrorsNameTheOptionAndTheBadPart) {
  const auto message = [](const char* text) {
    try {
      replay::parse_fault(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(message("imu-stop@x"),
            "--fault 'imu-stop@x': T 'x' is not a number of seconds (>= 0, e.g. 12.5)");
  EXPECT_NE(message("imu-stop@1+-2").find("DUR '-2'"), std::string::npos);
  EXPECT_NE(message("imu-halt@1").find("unknown KIND 'imu-halt'"), std::string::npos);
  EXPECT_NE(message("heartbeat-stop:200@1").find("NODE '200'"), std::string::npos);
  EXPECT_NE(message("tpdo-stop:5@1").find("only heartbeat-stop takes a :NODE"), std::string::npos);
  EXPECT_NE(message("tool-down").find("expected KIND@T[+DUR]"), std::string::npos);
}

TEST(ReplayToolAttempts, ResultsComeFromTheScenarioStepsInAttemptOrder) {
  testkit::TempDir dir;
  const auto session = simulated_session(dir);
  auto attempts = replay::load_attempts(session / "truth.csv");
  ASSERT_EQ(attempts.size(), 3U);
  for (const auto& a : attempts) {
    EXPECT_TRUE(a.ok) << "without a scenario every rundown is OK";
  }
  replay::apply_scenario_results(attempts, session / "scenario.toml");
  EXPECT_EQ(attempts[0].bolt, "B1");
  EXPECT_FALSE(attempts[0].ok);
  EXPECT_TRUE(attempts[0].expect_enable);
  EXPECT_EQ(attempts[1].bolt, "B1");
  EXPECT_TRUE(attempts[1].ok);
  EXPECT_EQ(attempts[2].bolt, "B5");
  EXPECT_FALSE(attempts[2].expect_enable);
}

/// A station's side of the Modbus link, as simple as it gets: Pset 1 selected, enable on,
/// the watchdog counting, results acknowledged; reconnects when the link drops.
class EnablingClient {
public:
  explicit EnablingClient(int port)
      : thread_([this, port] { run(port); }) {}
  ~EnablingClient() {
    stop_ = true;
    thread_.join();
  }
  int connects() const { return connects_; }
  int refused() const { return refused_; }

private:
  void run(int port) {
    const config::ModbusMap m;
    std::uint16_t watchdog = 0;
    while (!stop_) {
      modbus_t* ctx = modbus_new_tcp("127.0.0.1", port);
      modbus_set_response_timeout(ctx, 0, 500000);
      if (modbus_connect(ctx) != 0) {
        ++refused_;
        modbus_free(ctx);
        std::this_thread::sleep_for(50ms);
        continue;
      }
      ++connects_;
      bool ok = modbus_write_register(ctx, m.hr_pset_select, 1) == 1 &&
                modbus_write_bit(ctx, m.coil_tool_enable, 1) == 1;
      while (ok && !stop_) {
        ok = modbus_write_register(ctx, m.hr_watchdog, ++watchdog) == 1 &&
             modbus_write_bit(ctx, m.coil_result_ack, 1) == 1 &&
             modbus_write_bit(ctx, m.coil_tool_enable, 1) == 1;
        std::this_thread::sleep_for(50ms);
      }
      modbus_close(ctx);
      modbus_free(ctx);
    }
  }

  std::atomic<bool> stop_{false};
  std::atomic<int> connects_{0};
  std::atomic<int> refused_{0};
  std::thread thread_;
};

TEST(ReplayTool, RundownsEndAsTheScenarioSaysAndEveryAttemptIsSummarised) {
  testkit::TempDir dir;
  const auto session = simulated_session(dir);
  const int port = testsupport::free_tcp_port();
  const auto log = dir / "tool.jsonl";
  testkit::ChildProcess replay({"replay", session.string(), "--tool",
                                "tcp://127.0.0.1:" + std::to_string(port), "--tool-log",
                                log.string(), "--speed", "2", "--linger", "0.2"},
                               dir / "replay.out", dir / "replay.err");
  ASSERT_TRUE(testsupport::eventually(
      [&] { return replay.stderr_text().find("replay: ready") != std::string::npos; }, 30s))
      << replay.stderr_text();
  EXPECT_NE(replay.stderr_text().find("3 attempts, 1 NOK from scenario.toml"), std::string::npos)
      << replay.stderr_text();
  {
    EnablingClient client(port);
    EXPECT_EQ(replay.wait(), 0) << replay.stderr_text();
  }
  const auto rundowns = lines_with(log, "\"event\":\"rundown\"");
  // The tool is enabled at every attempt here (the client is no interlock): the B1 NOK,
  // the retry OK, and the B5 attempt runs as the scenario's (OK) attempt step.
  ASSERT_EQ(rundowns.size(), 3U) << testsupport::read_text(log);
  EXPECT_NE(rundowns[0].find("\"result\":\"nok\""), std::string::npos) << rundowns[0];
  EXPECT_NE(rundowns[1].find("\"result\":\"ok\""), std::string::npos) << rundowns[1];
  const auto attempts = lines_with(log, "\"event\":\"attempt\"");
  ASSERT_EQ(attempts.size(), 3U);
  const std::regex summary(
      R"re(^\{"t":[0-9]+\.[0-9]{6},"event":"attempt","attempt":([0-9]+),"bolt":"(B[0-9])",)re"
      R"re("expect_enable":(true|false),"ran":(true|false),"first_pull_ran":(true|false),)re"
      R"re("delay_ms":(-?[0-9]+\.[0-9]),"pulls":([0-9]+)\}$)re");
  const char* bolts[] = {"B1", "B1", "B5"};
  const char* expect[] = {"true", "true", "false"};
  for (std::size_t i = 0; i < attempts.size(); ++i) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(attempts[i], m, summary)) << attempts[i];
    EXPECT_EQ(m[1].str(), std::to_string(i + 1));
    EXPECT_EQ(m[2].str(), bolts[i]);
    EXPECT_EQ(m[3].str(), expect[i]);
    EXPECT_EQ(m[4].str(), "true");
    EXPECT_GE(std::stod(m[6].str()), 0.0);
    EXPECT_GE(std::stoi(m[7].str()), 1);
  }
  const auto enables = lines_with(log, "\"event\":\"enable\"");
  ASSERT_FALSE(enables.empty());
  EXPECT_NE(enables.front().find("\"on\":true,\"bolt_index\":0,\"pset\":1"), std::string::npos)
      << enables.front();
}

TEST(ReplayTool, ToolDownClosesTheControllerAndItListensAgainAfterTheDuration) {
  testkit::TempDir dir;
  const auto session = simulated_session(dir);
  const int port = testsupport::free_tcp_port();
  const auto log = dir / "tool.jsonl";
  testkit::ChildProcess replay({"replay", session.string(), "--tool",
                                "tcp://127.0.0.1:" + std::to_string(port), "--tool-log",
                                log.string(), "--fault", "tool-down@1+1.5", "--linger", "0.2"},
                               dir / "replay.out", dir / "replay.err");
  ASSERT_TRUE(testsupport::eventually(
      [&] { return replay.stderr_text().find("replay: ready") != std::string::npos; }, 30s));
  EnablingClient client(port);
  ASSERT_TRUE(testsupport::eventually(
      [&] { return lines_with(dir / "replay.out", "\"phase\":\"end\"").size() == 1; }, 30s))
      << replay.stdout_text();
  ASSERT_TRUE(testsupport::eventually([&] { return client.connects() >= 2; }, 10s))
      << "the client gets back in once the controller listens again";
  EXPECT_GT(client.refused(), 0) << "while down, connections are refused";
  const auto out = lines_with(dir / "replay.out", "\"event\":\"fault\"");
  ASSERT_EQ(out.size(), 2U);
  EXPECT_NE(out[0].find("\"kind\":\"tool-down\",\"phase\":\"begin\""), std::string::npos);
  EXPECT_NE(out[1].find("\"kind\":\"tool-down\",\"phase\":\"end\""), std::string::npos);
  EXPECT_EQ(lines_with(log, "\"event\":\"fault\"").size(), 2U) << "the tool log has them too";
  replay.terminate();
  EXPECT_EQ(replay.wait(), 0);
}

// heartbeat-stop:NODE and tpdo-stop withhold exactly their frames, from T for DUR, on a
// real `fastrack vcan` bus; the other frames keep coming.
TEST(ReplayCanFaults, HeartbeatAndPdoFramesAreWithheldForTheirWindow) {
  testkit::TempDir dir;
  const auto session = simulated_session(dir);
  const auto sock = dir / "can.sock";
  testkit::ChildProcess vcan({"vcan", "--quiet", sock.string()}, dir / "vcan.out",
                             dir / "vcan.err");
  ASSERT_TRUE(testkit::wait_for_path(sock));
  boost::asio::io_context io;
  auto listener = balancer::open_can_endpoint(io, "unix:" + sock.string());
  // Frames stamped on the wall clock, as the replay stamps its fault lines: the windows
  // are judged against the replay's own begin/end lines, so a loaded machine that
  // delays the replay's start or its frames shifts both sides alike.
  const auto wall_now = [] {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  struct Seen {
    double t;
    std::uint32_t id;
  };
  std::vector<Seen> seen;
  listener->start(
      [&](TimeNs, const protocol::CanFrame& f) {
        seen.push_back({wall_now(), f.id});
      },
      [](const std::string&) {});
  testkit::ChildProcess replay({"replay", session.string(), "--can", "unix:" + sock.string(),
                                "--speed", "1", "--fault", "heartbeat-stop:0x12@1+1", "--fault",
                                "tpdo-stop@2.5+1", "--linger", "0.1"},
                               dir / "replay.out", dir / "replay.err");
  const auto fault_lines = [&] { return lines_with(dir / "replay.out", "\"event\":\"fault\""); };
  // Until TPDO2 has been back for 0.6 s after the last fault ended.
  double until = 0.0;
  ASSERT_TRUE(testkit::run_until(
      io,
      [&] {
        if (until == 0.0 && fault_lines().size() == 4U) {
          until = wall_now() + 0.6;
        }
        return until != 0.0 && wall_now() > until;
      },
      std::chrono::seconds(30)))
      << replay.stderr_text();
  replay.terminate();
  EXPECT_EQ(replay.wait(), 0);
  const auto out = fault_lines();
  ASSERT_EQ(out.size(), 4U);
  EXPECT_NE(out[0].find("\"kind\":\"heartbeat-stop\",\"phase\":\"begin\",\"node\":18"),
            std::string::npos)
      << out[0];
  const auto wall_of_line = [](const std::string& line) {
    return std::stod(line.substr(line.find("\"t\":") + 4));
  };
  // out: heartbeat begin, heartbeat end, tpdo begin, tpdo end (in time order).
  const double hb_begin = wall_of_line(out[0]), hb_end = wall_of_line(out[1]);
  const double pdo_begin = wall_of_line(out[2]), pdo_end = wall_of_line(out[3]);
  const auto count = [&](double from, double to, auto match) {
    return std::count_if(seen.begin(), seen.end(),
                         [&](const Seen& s) { return s.t >= from && s.t < to && match(s.id); });
  };
  const auto hb12 = [](std::uint32_t id) { return id == 0x712; };
  const auto hb11 = [](std::uint32_t id) { return id == 0x711; };
  const auto tpdo = [](std::uint32_t id) { return id > 0x280 && id <= 0x2FF; };
  // 0.1 s inside each window for frames already in flight when the line was written.
  EXPECT_EQ(count(hb_begin + 0.1, hb_end - 0.1, hb12), 0) << "node 0x12's heartbeat withheld";
  EXPECT_GT(count(hb_begin, hb_end, hb11), 0) << "node 0x11's heartbeat still sent";
  EXPECT_GT(count(hb_end, pdo_begin, hb12), 0) << "node 0x12's heartbeat back";
  EXPECT_EQ(count(pdo_begin + 0.1, pdo_end - 0.1, tpdo), 0) << "no TPDO2 during tpdo-stop";
  EXPECT_GT(count(pdo_begin, pdo_end, hb11), 0) << "heartbeats during tpdo-stop";
  EXPECT_GT(count(pdo_end, pdo_end + 0.6, tpdo), 0) << "TPDO2 back";
}

TEST(ReplayTool, AFaultForADeviceTheReplayDoesNotRunIsAnError) {
  testkit::TempDir dir;
  const auto session = simulated_session(dir);
  testkit::ChildProcess replay(
      {"replay", session.string(), "--tool", "tcp://127.0.0.1:0", "--fault", "imu-stop@1"},
      dir / "replay.out", dir / "replay.err");
  EXPECT_EQ(replay.wait(), 1);
  EXPECT_NE(replay.stderr_text().find("--fault 'imu-stop@1': imu-stop needs --imu-link"),
            std::string::npos)
      << replay.stderr_text();
}

} // namespace
} // namespace fastrack
