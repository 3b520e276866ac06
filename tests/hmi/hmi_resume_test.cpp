// A stationd restart mid-cycle with NOK results in the journal: the resumed cycle's page
// shows each position's NOK count, attempts and the last result as before the restart,
// and the interlock counts those NOKs against the retries (three at the due bolt with
// nok_retries 2: the NOK limit is raised again at once). stationd runs as a process on
// loopback (vcan for its CAN endpoint; no IMU and no tool controller: the links are
// stale, which a resume does not need) and the test reads the page's WebSocket.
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
#include <nlohmann/json.hpp>

namespace fastrack {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;
using testsupport::ChildProcess;
using testsupport::ChildStdio;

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

TEST(HmiResume, TheResumedCyclesNokCountsAreOnThePageAndCountAgainstTheRetries) {
  testsupport::TempDir dir("fastrack-hmi-resume");
  const std::string source = FASTRACK_SOURCE_DIR;
  const int port = testsupport::free_tcp_port();
  const auto station_file = dir.path() / "station.toml";
  {
    std::ifstream in(source + "/config/stations/twelve_bolt.toml");
    std::ofstream out(station_file);
    out << in.rdbuf() << "\n[hmi]\nlisten = \"127.0.0.1:" << port << "\"\n";
  }
  const config::Station station = config::load_station(station_file);
  ASSERT_GE(station.sequence.size(), 3u);
  const std::string first = station.sequence[0];
  const std::string second = station.sequence[1];
  {
    // Before the restart: the first bolt OK, the second NOK three times (nok_retries 2).
    journal::Journal j(dir.path() / "journal.db");
    const std::int64_t cycle = j.start_cycle(station.name, station.sequence, 1);
    j.record_fastening(fastening(cycle, first, 0, 1, true));
    for (int attempt = 1; attempt <= 3; ++attempt) {
      j.record_fastening(fastening(cycle, second, 1, attempt, false));
    }
  }
  const auto sock = dir.path() / "can.sock";
  ChildStdio vcan_io;
  vcan_io.stdout_file = dir.path() / "vcan.out";
  vcan_io.stderr_file = dir.path() / "vcan.err";
  ChildProcess vcan({testsupport::fastrack_binary().string(), "vcan", "--quiet", sock.string()},
                    vcan_io);
  ASSERT_TRUE(testsupport::wait_for_path(sock, std::chrono::seconds(20)));
  ChildStdio io;
  io.stdout_file = dir.path() / "stationd.out";
  io.stderr_file = dir.path() / "stationd.err";
  ChildProcess stationd(
      {testsupport::stationd_binary().string(), "--station", station_file.string(), "--imu",
       (dir.path() / "no-imu").string(), "--can", "unix:" + sock.string(), "--tool",
       "tcp://127.0.0.1:" + std::to_string(testsupport::free_tcp_port()), "--journal",
       (dir.path() / "journal.db").string(), "--no-sync", "--status-socket",
       (dir.path() / "stationd.sock").string(), "--hmi-web", source + "/controller/hmi/web"},
      io);

  asio::io_context ctx;
  websocket::stream<tcp::socket> ws(ctx);
  const bool connected = testsupport::eventually(
      [&] {
        boost::system::error_code ec;
        ws.next_layer().close(ec);
        ws.next_layer().connect(
            tcp::endpoint(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)),
            ec);
        return !ec;
      },
      std::chrono::seconds(30));
  ASSERT_TRUE(connected) << testsupport::read_text(dir.path() / "stationd.err");
  const std::string origin = "http://127.0.0.1:" + std::to_string(port);
  ws.set_option(websocket::stream_base::decorator(
      [origin](websocket::request_type& r) { r.set(beast::http::field::origin, origin); }));
  ws.handshake("127.0.0.1:" + std::to_string(port), "/ws");
  json state;
  for (int i = 0; i < 200; ++i) { // states come at the page rate: a few seconds at most
    beast::flat_buffer buffer;
    ws.read(buffer);
    json m = json::parse(beast::buffers_to_string(buffer.data()));
    if (m["type"] == "state" && m["cycle"]["active"] == true && m["alarm"]["kind"] != "none") {
      state = m;
      break;
    }
  }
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
  ws.close(websocket::close_code::normal);
  stationd.terminate();
  ASSERT_TRUE(stationd.wait(std::chrono::seconds(20)).has_value());
  EXPECT_NE(testsupport::read_text(dir.path() / "stationd.out").find("resuming cycle 1"),
            std::string::npos);
}

} // namespace
} // namespace fastrack
