// ToolSimulator through its library API with a plain libmodbus client on loopback TCP: what
// a tool controller does with the generic map (wire.md §3), checked register by register.
#include <fastrack/toolctl/register_map.hpp>
#include <fastrack/toolsim/tool_simulator.hpp>

#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

namespace fastrack::toolsim {
namespace {

using namespace std::chrono_literals;

template <class Predicate>
bool eventually(Predicate done, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (done()) {
      return true;
    }
    std::this_thread::sleep_for(10ms);
  }
  return done();
}

/// A bare libmodbus client: the test speaks the map itself.
class Client {
public:
  explicit Client(int port)
      : ctx_(modbus_new_tcp("127.0.0.1", port)) {
    modbus_set_response_timeout(ctx_, 2, 0);
    connected_ = modbus_connect(ctx_) == 0;
  }
  ~Client() {
    modbus_close(ctx_);
    modbus_free(ctx_);
  }
  bool connected() const { return connected_; }
  bool coil(int a, bool on) { return modbus_write_bit(ctx_, a, on ? 1 : 0) == 1; }
  int write(int a, std::uint16_t v) { return modbus_write_register(ctx_, a, v); }
  int write_many(int a, std::vector<std::uint16_t> v) {
    return modbus_write_registers(ctx_, a, static_cast<int>(v.size()), v.data());
  }
  std::vector<std::uint16_t> inputs(int a, int n) {
    std::vector<std::uint16_t> v(static_cast<std::size_t>(n));
    EXPECT_EQ(modbus_read_input_registers(ctx_, a, n, v.data()), n) << modbus_strerror(errno);
    return v;
  }
  std::vector<std::uint8_t> discrete(int a, int n) {
    std::vector<std::uint8_t> v(static_cast<std::size_t>(n));
    EXPECT_EQ(modbus_read_input_bits(ctx_, a, n, v.data()), n) << modbus_strerror(errno);
    return v;
  }
  bool read_coil(int a) {
    std::uint8_t v = 0;
    EXPECT_EQ(modbus_read_bits(ctx_, a, 1, &v), 1);
    return v != 0;
  }

private:
  modbus_t* ctx_;
  bool connected_ = false;
};

class ToolSimulatorTest : public ::testing::Test {
protected:
  ToolSimulatorTest() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "fastrack-toolsim-XXXXXX").string();
    dir = ::mkdtemp(pattern.data());
    params.log = dir / "tool.jsonl";
    params.rundown_ms = 100.0;
  }
  ~ToolSimulatorTest() override {
    sim.reset();
    std::filesystem::remove_all(dir);
  }
  void start() {
    sim = std::make_unique<ToolSimulator>(params);
    sim->start();
    client = std::make_unique<Client>(sim->port());
    ASSERT_TRUE(client->connected());
  }
  std::vector<std::string> log() const {
    std::ifstream in(params.log);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) {
      lines.push_back(l);
    }
    return lines;
  }
  /// Select a Pset, feed the watchdog, enable.
  void enable(std::uint16_t pset) {
    ASSERT_EQ(client->write(0, pset), 1);
    ASSERT_EQ(client->write(4, ++watchdog), 1);
    ASSERT_TRUE(client->coil(0, true));
  }

  std::filesystem::path dir;
  ToolSimulatorParams params;
  std::unique_ptr<ToolSimulator> sim;
  std::unique_ptr<Client> client;
  std::uint16_t watchdog = 0;
};

TEST_F(ToolSimulatorTest, PsetActiveFollowsPsetSelectAndRejectsOutOfRange) {
  start();
  ASSERT_EQ(client->write(0, 42), 1);
  EXPECT_EQ(client->inputs(1, 1)[0], 42);
  EXPECT_EQ(client->write(0, 1000), -1);
  EXPECT_EQ(errno, EMBXILVAL); // exception 03 ILLEGAL DATA VALUE
  EXPECT_EQ(client->write_many(0, {1000, 0, 0}), -1);
  EXPECT_EQ(client->inputs(1, 1)[0], 42);
  EXPECT_EQ(client->write_many(0, {999, 0, 2550, 3}), 4);
  EXPECT_EQ(client->inputs(1, 1)[0], 999);
  EXPECT_EQ(sim->state().torque_target_cnm, 2550);
  EXPECT_EQ(sim->state().bolt_index, 3);
}

TEST_F(ToolSimulatorTest, RundownOnlyWhileEnabledWritesTheResultBlock) {
  start();
  EXPECT_FALSE(sim->trigger_attempt(true)); // not enabled: nothing runs
  enable(7);
  ASSERT_EQ(client->write_many(1, {0, 2550}), 2);
  const auto status = client->inputs(0, 1)[0];
  EXPECT_EQ(status, toolctl::status_bit::kReady | toolctl::status_bit::kEnabledEcho);
  ASSERT_TRUE(sim->trigger_attempt(false));
  EXPECT_FALSE(sim->trigger_attempt(true)); // already running
  EXPECT_NE(client->inputs(0, 1)[0] & toolctl::status_bit::kRunning, 0);
  EXPECT_EQ(client->discrete(1, 1)[0], 1); // RUNNING as a discrete input too
  ASSERT_TRUE(eventually([&] { return client->inputs(3, 1)[0] == 1; }, 5s));
  const auto r = client->inputs(0, 13);
  EXPECT_EQ(r[2], 0); // RESULT_SEQ high word
  EXPECT_EQ(r[3], 1);
  EXPECT_EQ(r[4], 0); // NOK
  EXPECT_EQ(r[5], 0); // torque low
  EXPECT_EQ(toolctl::join_i32(r[7], r[8]), 2040);
  EXPECT_EQ(toolctl::join_i32(r[9], r[10]), 300);
  EXPECT_EQ(r[11], 7);
  EXPECT_NE(r[0] & toolctl::status_bit::kLastNok, 0);
  EXPECT_EQ(r[0] & toolctl::status_bit::kRunning, 0);

  // Until RESULT_ACK the next attempt is refused; the ack is a pulse the controller clears.
  EXPECT_TRUE(sim->state().result_pending);
  EXPECT_FALSE(sim->trigger_attempt(true));
  ASSERT_TRUE(client->coil(1, true));
  EXPECT_FALSE(client->read_coil(1));
  EXPECT_FALSE(sim->state().result_pending);
  ASSERT_TRUE(sim->trigger_attempt(true));
  ASSERT_TRUE(eventually([&] { return sim->state().result_seq == 2; }, 5s));
  EXPECT_NE(client->inputs(0, 1)[0] & toolctl::status_bit::kLastOk, 0);

  // The change of TOOL_ENABLE has its own line; the rest are rundowns and refusals.
  std::vector<std::string> lines;
  std::vector<std::string> enables;
  for (const auto& line : log()) {
    (line.find("\"event\":\"enable\"") != std::string::npos ? enables : lines).push_back(line);
  }
  ASSERT_EQ(enables.size(), 1U);
  EXPECT_NE(enables[0].find("\"on\":true,\"bolt_index\":0,\"pset\":7"), std::string::npos)
      << enables[0];
  ASSERT_EQ(lines.size(), 5U);
  EXPECT_NE(lines[0].find("\"event\":\"refused\""), std::string::npos);
  EXPECT_NE(lines[0].find("\"reason\":\"not enabled\""), std::string::npos);
  EXPECT_NE(lines[1].find("\"reason\":\"already running\""), std::string::npos);
  EXPECT_NE(lines[2].find("\"event\":\"rundown\""), std::string::npos);
  EXPECT_NE(lines[2].find("\"result\":\"nok\""), std::string::npos);
  EXPECT_NE(lines[2].find("\"torque_target_cnm\":2550"), std::string::npos);
  EXPECT_NE(lines[3].find("\"reason\":\"result not acknowledged\""), std::string::npos);
  EXPECT_NE(lines[4].find("\"result\":\"ok\""), std::string::npos);
}

TEST_F(ToolSimulatorTest, WatchdogSilenceClearsEnable) {
  params.watchdog_timeout_ms = 600.0;
  start();
  enable(3);
  // Fed: enable stays.
  for (int i = 0; i < 6; ++i) {
    ASSERT_EQ(client->write(4, ++watchdog), 1);
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_TRUE(client->read_coil(0));
  // Silent: enable drops, ENABLED_ECHO with it.
  ASSERT_TRUE(eventually([&] { return !client->read_coil(0); }, 5s));
  EXPECT_EQ(client->inputs(0, 1)[0] & toolctl::status_bit::kEnabledEcho, 0);
  EXPECT_EQ(sim->state().watchdog_timeouts, 1);
  EXPECT_FALSE(sim->trigger_attempt(true));
  // The log has the enable and the watchdog's drop of it.
  std::vector<std::string> enables;
  for (const auto& line : log()) {
    if (line.find("\"event\":\"enable\"") != std::string::npos) {
      enables.push_back(line);
    }
  }
  ASSERT_EQ(enables.size(), 2U);
  EXPECT_NE(enables[0].find("\"on\":true"), std::string::npos);
  EXPECT_NE(enables[1].find("\"on\":false"), std::string::npos);
}

TEST_F(ToolSimulatorTest, OffTheNetworkItDropsEveryConnectionAndListensAgainOnItsPort) {
  start();
  const auto port = sim->port();
  ASSERT_EQ(client->write(4, 1), 1);
  sim->set_down(true);
  // The connection is closed and nobody listens: a new client is refused, a request on the
  // old connection fails. (set_down is carried out by the server's thread: wait for it; a
  // request that merely timed out on a loaded machine proves nothing.)
  EXPECT_TRUE(eventually([&] { return !Client(port).connected(); }, 5s));
  EXPECT_TRUE(eventually([&] { return sim->state().clients == 0; }, 5s));
  EXPECT_EQ(client->write(4, 2), -1);
  sim->set_down(false);
  std::unique_ptr<Client> again;
  ASSERT_TRUE(eventually(
      [&] {
        again = std::make_unique<Client>(port);
        return again->connected();
      },
      5s));
  EXPECT_EQ(again->write(4, 3), 1);
  EXPECT_EQ(sim->port(), port);
  sim->log_event("note", ",\"k\":1");
  const auto lines = log();
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines.back().find("\"event\":\"note\",\"k\":1}"), std::string::npos) << lines.back();
}

TEST_F(ToolSimulatorTest, DroppingEnableAbortsARundownAsNok) {
  params.rundown_ms = 5000.0;
  start();
  enable(4);
  ASSERT_TRUE(sim->trigger_attempt(true));
  ASSERT_TRUE(client->coil(0, false));
  const auto r = client->inputs(0, 13);
  EXPECT_EQ(r[3], 1);  // a result at once
  EXPECT_EQ(r[4], 0);  // NOK
  EXPECT_EQ(r[12], 2); // ERROR_CODE 2: enable dropped
}

TEST_F(ToolSimulatorTest, FaultRefusesUntilFaultReset) {
  start();
  enable(5);
  sim->inject_fault(9);
  const auto r = client->inputs(0, 13);
  EXPECT_NE(r[0] & toolctl::status_bit::kFault, 0);
  EXPECT_EQ(r[0] & toolctl::status_bit::kReady, 0);
  EXPECT_EQ(r[12], 9);
  EXPECT_FALSE(sim->trigger_attempt(true));
  ASSERT_TRUE(client->coil(2, true));
  EXPECT_FALSE(client->read_coil(2));
  EXPECT_NE(client->inputs(0, 1)[0] & toolctl::status_bit::kReady, 0);
  EXPECT_TRUE(sim->trigger_attempt(true));
}

TEST_F(ToolSimulatorTest, ScenarioResultsRunOncePerEnable) {
  params.results = {true, false};
  params.attempt_delay_ms = 50.0;
  start();
  enable(6);
  ASSERT_TRUE(eventually([&] { return sim->state().result_seq == 1; }, 5s));
  EXPECT_EQ(client->inputs(4, 1)[0], 1); // first scenario entry: OK
  ASSERT_TRUE(client->coil(1, true));
  ASSERT_TRUE(client->coil(0, false));
  enable(6);
  ASSERT_TRUE(eventually([&] { return sim->state().result_seq == 2; }, 5s));
  EXPECT_EQ(client->inputs(4, 1)[0], 0); // second: NOK
  ASSERT_TRUE(client->coil(1, true));
  ASSERT_TRUE(client->coil(0, false));
  enable(6);
  std::this_thread::sleep_for(300ms); // the list is used up: no third rundown
  EXPECT_EQ(sim->state().result_seq, 2U);
  EXPECT_EQ(sim->state().rundowns, 2);
}

TEST_F(ToolSimulatorTest, ServesSeveralClientsAtOnce) {
  start();
  Client second(sim->port());
  ASSERT_TRUE(second.connected());
  ASSERT_EQ(client->write(0, 17), 1);
  EXPECT_EQ(second.inputs(1, 1)[0], 17);
  EXPECT_TRUE(eventually([&] { return sim->state().clients == 2; }, 5s));
}

TEST_F(ToolSimulatorTest, ControlLines) {
  start();
  EXPECT_EQ(sim->control("attempt ok"), "{\"attempt\":\"ok\",\"ran\":false}");
  EXPECT_EQ(sim->control("fault 12"), "{\"fault\":12}");
  EXPECT_NE(sim->control("status").find("\"fault\":true"), std::string::npos);
  EXPECT_THROW(sim->control("attempt maybe"), std::invalid_argument);
  EXPECT_THROW(sim->control("fault x"), std::invalid_argument);
  EXPECT_THROW(sim->control("status now"), std::invalid_argument);
}

} // namespace
} // namespace fastrack::toolsim
