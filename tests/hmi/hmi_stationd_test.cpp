// stationd as a process on loopback with its page (vcan for its CAN endpoint; no IMU:
// that link is stale, which neither test needs), read through the page's WebSocket.
// - A restart mid-cycle with NOK results in the journal: the resumed cycle's page shows
//   each position's NOK count, attempts and the last result as before the restart, and
//   the interlock counts those NOKs against the retries (three at the due bolt with
//   nok_retries 2: the NOK limit is raised again at once).
// - Part identity: `fastrack status --command "cycle-start PART"` starts a cycle with that
//   part id; the page shows it, the journal records it with the cycle, and the Open
//   Protocol controller (fastrack toolsim) receives it in MID 0050.
#include <fastrack/config/station.hpp>
#include <fastrack/journal/journal.hpp>
#include <fastrack/testsupport/child_process.hpp>
#include <fastrack/testsupport/free_port.hpp>
#include <fastrack/testsupport/temp_dir.hpp>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

namespace fastrack {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;
using testsupport::ChildProcess;
using testsupport::ChildStdio;

ChildStdio to_files(const std::filesystem::path& dir, const std::string& name) {
  ChildStdio io;
  io.stdout_file = dir / (name + ".out");
  io.stderr_file = dir / (name + ".err");
  return io;
}

class StationdPage : public ::testing::Test {
protected:
  testsupport::TempDir dir{"fastrack-hmi-stationd"};
  const std::string source = FASTRACK_SOURCE_DIR;
  const int port = testsupport::free_tcp_port();
  std::filesystem::path station_file = dir.path() / "station.toml";
  std::unique_ptr<ChildProcess> vcan;
  std::unique_ptr<ChildProcess> stationd;
  asio::io_context ctx;
  std::unique_ptr<websocket::stream<tcp::socket>> ws;

  /// The twelve-bolt station with [hmi] on `port` and the tool controller at `controller`.
  config::Station write_station(const std::string& controller) {
    std::ifstream in(source + "/config/stations/twelve_bolt.toml");
    std::stringstream text;
    text << in.rdbuf();
    std::ofstream out(station_file);
    out << std::regex_replace(text.str(), std::regex("\ncontroller = \"[^\"]*\""),
                              "\ncontroller = \"" + controller + "\"")
        << "\n[hmi]\nlisten = \"127.0.0.1:" << port << "\"\n";
    out.close();
    return config::load_station(station_file);
  }

  std::filesystem::path journal() const { return dir.path() / "journal.db"; }
  std::filesystem::path status_socket() const { return dir.path() / "stationd.sock"; }

  void start_stationd(const std::string& tool) {
    const auto sock = dir.path() / "can.sock";
    vcan = std::make_unique<ChildProcess>(
        std::vector<std::string>{testsupport::fastrack_binary().string(), "vcan", "--quiet",
                                 sock.string()},
        to_files(dir.path(), "vcan"));
    ASSERT_TRUE(testsupport::wait_for_path(sock, std::chrono::seconds(20)));
    stationd = std::make_unique<ChildProcess>(
        std::vector<std::string>{
            testsupport::stationd_binary().string(), "--station", station_file.string(), "--imu",
            (dir.path() / "no-imu").string(), "--can", "unix:" + sock.string(), "--tool", tool,
            "--journal", journal().string(), "--no-sync", "--status-socket",
            status_socket().string(), "--hmi-web", source + "/controller/hmi/web"},
        to_files(dir.path(), "stationd"));
    ws = std::make_unique<websocket::stream<tcp::socket>>(ctx);
    const bool connected = testsupport::eventually(
        [&] {
          boost::system::error_code ec;
          ws->next_layer().close(ec);
          ws->next_layer().connect(
              tcp::endpoint(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)),
              ec);
          return !ec;
        },
        std::chrono::seconds(30));
    ASSERT_TRUE(connected) << testsupport::read_text(dir.path() / "stationd.err");
    const std::string origin = "http://127.0.0.1:" + std::to_string(port);
    ws->set_option(websocket::stream_base::decorator(
        [origin](websocket::request_type& r) { r.set(beast::http::field::origin, origin); }));
    ws->handshake("127.0.0.1:" + std::to_string(port), "/ws");
  }

  /// The first page state that `wanted` accepts (states come at the page rate).
  json state_where(const std::function<bool(const json&)>& wanted) {
    for (int i = 0; i < 300; ++i) {
      beast::flat_buffer buffer;
      ws->read(buffer);
      json m = json::parse(beast::buffers_to_string(buffer.data()));
      if (m["type"] == "state" && wanted(m)) {
        return m;
      }
    }
    return json();
  }

  int stop_stationd() {
    boost::system::error_code ec;
    ws->close(websocket::close_code::normal, ec);
    stationd->terminate();
    EXPECT_TRUE(stationd->wait(std::chrono::seconds(20)).has_value());
    return stationd->exit_code();
  }
};

journal::FasteningRecord fastening(std::int64_t cycle, const std::string& bolt, int position,
                                   int attempt, bool ok) {
  journal::FasteningRecord f;
  f.cycle = cycle;
  f.bolt = bolt;
  f.sequence_index = position;
  f.attempt = attempt;
  f.pset = 1;
  f.torque_target_cnm = 2500;
  f.ok = ok;
  f.final_torque_cnm = ok ? 2510 : 800;
  f.final_angle_ddeg = ok ? 1800 : 300;
  f.identified_by = "test";
  f.time = attempt;
  return f;
}

TEST_F(StationdPage, TheResumedCyclesNokCountsAreOnThePageAndCountAgainstTheRetries) {
  const config::Station station =
      write_station("tcp://127.0.0.1:" + std::to_string(testsupport::free_tcp_port()));
  ASSERT_GE(station.sequence.size(), 3u);
  const std::string first = station.sequence[0];
  const std::string second = station.sequence[1];
  {
    // Before the restart: the first bolt OK, the second NOK three times (nok_retries 2).
    journal::Journal j(journal());
    const std::int64_t cycle = j.start_cycle(station.name, station.sequence, 1);
    j.record_fastening(fastening(cycle, first, 0, 1, true));
    for (int attempt = 1; attempt <= 3; ++attempt) {
      j.record_fastening(fastening(cycle, second, 1, attempt, false));
    }
  }
  start_stationd("tcp://127.0.0.1:" + std::to_string(testsupport::free_tcp_port()));
  const json state = state_where(
      [](const json& m) { return m["cycle"]["active"] == true && m["alarm"]["kind"] != "none"; });
  ASSERT_FALSE(state.is_null()) << "no resumed cycle with its alarm on the page";
  const json& bolts = state["bolts"];
  ASSERT_GE(bolts.size(), 3u);
  EXPECT_EQ(bolts[0]["id"], first);
  EXPECT_EQ(bolts[0]["state"], "ok");
  EXPECT_EQ(bolts[1]["id"], second);
  EXPECT_EQ(bolts[1]["state"], "nok");
  EXPECT_EQ(bolts[1]["nok"], 3);
  EXPECT_EQ(bolts[1]["attempts"], 3);
  EXPECT_EQ(bolts[1]["due"], true);
  EXPECT_EQ(bolts[2]["state"], "pending");
  EXPECT_EQ(bolts[2]["nok"], 0);
  EXPECT_EQ(state["result"]["bolt"], second);
  EXPECT_EQ(state["result"]["ok"], false);
  EXPECT_EQ(state["result"]["attempt"], 3);
  // The interlock counted them: the NOK limit, in the operator's words.
  EXPECT_EQ(state["alarm"]["kind"], "NOK limit");
  EXPECT_NE(state["alarm"]["text"].get<std::string>().find("NOK too many times at " + second),
            std::string::npos)
      << state["alarm"].dump();
  EXPECT_EQ(stop_stationd(), 0);
  EXPECT_NE(testsupport::read_text(dir.path() / "stationd.out").find("resuming cycle 1"),
            std::string::npos);
}

TEST_F(StationdPage, APartIdFromTheStatusSocketIsOnThePageInTheJournalAndInMid0050) {
  const int tool_port = testsupport::free_tcp_port();
  const std::string controller = "openprotocol://127.0.0.1:" + std::to_string(tool_port);
  write_station(controller);
  ChildStdio tool_io;
  tool_io.stdin_pipe = true;
  tool_io.stdout_pipe = true;
  tool_io.stderr_file = dir.path() / "toolsim.err";
  ChildProcess toolsim({testsupport::fastrack_binary().string(), "toolsim", "--listen", controller,
                        "--station", station_file.string()},
                       tool_io);
  start_stationd(controller);
  ASSERT_FALSE(state_where([](const json& m) { return m["cycle"]["active"] == false; }).is_null());

  ChildProcess status({testsupport::fastrack_binary().string(), "status", "--socket",
                       status_socket().string(), "--command", "cycle-start VIN-0077"},
                      to_files(dir.path(), "status"));
  ASSERT_TRUE(status.wait(std::chrono::seconds(20)).has_value());
  EXPECT_EQ(status.exit_code(), 0) << testsupport::read_text(dir.path() / "status.err");
  const json state = state_where([](const json& m) { return m["cycle"]["active"] == true; });
  ASSERT_FALSE(state.is_null()) << "no cycle started";
  EXPECT_EQ(state["cycle"]["part_id"], "VIN-0077");

  // The controller got it in MID 0050 (toolsim's "status": the last 0050's part id).
  std::string tool_state;
  const bool sent = testsupport::eventually(
      [&] {
        toolsim.write_line("status");
        const auto line = toolsim.read_line(std::chrono::seconds(2));
        tool_state = line.value_or("");
        return tool_state.find("\"part_id\":\"VIN-0077\"") != std::string::npos;
      },
      std::chrono::seconds(20));
  EXPECT_TRUE(sent) << tool_state;

  EXPECT_EQ(stop_stationd(), 0);
  journal::Journal j(journal());
  const auto cycle = j.cycle(1);
  ASSERT_TRUE(cycle.has_value());
  EXPECT_EQ(cycle->part_id, std::optional<std::string>("VIN-0077"));
}

} // namespace
} // namespace fastrack
