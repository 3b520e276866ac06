// `fastrack vcan` as a child process, clients over real AF_UNIX SOCK_SEQPACKET sockets.
#include "devices_testkit.hpp"

#include <fastrack/balancer/can_endpoint.hpp>
#include <fastrack/protocol/balancer.hpp>

#include <gtest/gtest.h>

#include <set>

namespace fastrack {
namespace {

using balancer::CanFrame;

TEST(Vcan, EveryFrameReachesAllOtherClientsButNotItsSender) {
  testkit::TempDir dir;
  const auto sock = dir / "can.sock";
  testkit::ChildProcess vcan({"vcan", sock.string()}, dir / "out", dir / "err");
  ASSERT_TRUE(testkit::wait_for_path(sock)) << vcan.stderr_text();
  boost::asio::io_context io;
  const std::string spec = "unix:" + sock.string();
  std::array<std::unique_ptr<balancer::CanEndpoint>, 3> clients;
  std::array<std::vector<CanFrame>, 3> heard;
  for (std::size_t i = 0; i < 3; ++i) {
    clients[i] = balancer::open_can_endpoint(io, spec);
  }
  // connect() returns before the bus accept()s; a hello round makes sure every client
  // is on the bus (a frame is only delivered to clients already accepted).
  std::array<std::set<std::uint32_t>, 3> hellos;
  for (std::size_t i = 0; i < 3; ++i) {
    clients[i]->start(
        [&heard, &hellos, i](TimeNs, const CanFrame& f) {
          if (f.id >= 0x7E0 && f.id < 0x7E3) {
            hellos[i].insert(f.id);
          } else {
            heard[i].push_back(f);
          }
        },
        nullptr);
  }
  ASSERT_TRUE(testkit::run_until(io, [&] {
    for (std::size_t i = 0; i < 3; ++i) {
      CanFrame hello;
      hello.id = 0x7E0 + static_cast<std::uint32_t>(i);
      clients[i]->send(hello);
    }
    return hellos[0].size() == 2 && hellos[1].size() == 2 && hellos[2].size() == 2;
  }));
  const CanFrame tpdo = protocol::make_tpdo2(0x11, 0x0016D9C0);
  clients[0]->send(tpdo);
  clients[1]->send(protocol::make_sync());
  ASSERT_TRUE(testkit::run_until(
      io, [&] { return heard[0].size() == 1 && heard[1].size() == 1 && heard[2].size() == 2; }));
  EXPECT_EQ(heard[0][0], protocol::make_sync());
  EXPECT_EQ(heard[1][0], tpdo);
  EXPECT_EQ(heard[2][0].id, tpdo.id);
  EXPECT_EQ(clients[0]->counters().malformed, 0U);

  // SIGTERM: clean exit, socket file removed.
  vcan.terminate();
  EXPECT_EQ(vcan.wait(), 0);
  EXPECT_FALSE(std::filesystem::exists(sock));
  EXPECT_NE(vcan.stderr_text().find("vcan: 3 clients, "), std::string::npos) << vcan.stderr_text();
}

TEST(Vcan, ClientSeesTheBusGoAway) {
  testkit::TempDir dir;
  const auto sock = dir / "can.sock";
  auto vcan = std::make_unique<testkit::ChildProcess>(
      std::vector<std::string>{"vcan", sock.string()}, dir / "out", dir / "err");
  ASSERT_TRUE(testkit::wait_for_path(sock));
  boost::asio::io_context io;
  auto client = balancer::open_can_endpoint(io, "unix:" + sock.string());
  std::string cause;
  client->start(nullptr, [&](const std::string& c) { cause = c; });
  vcan.reset(); // SIGTERM and reaped
  ASSERT_TRUE(testkit::run_until(io, [&] { return !cause.empty(); }));
  EXPECT_NE(cause.find("unix:" + sock.string()), std::string::npos) << cause;
  EXPECT_FALSE(client->is_open());
}

TEST(CanEndpoint, BadEndpointsFailWithAClearMessage) {
  boost::asio::io_context io;
  try {
    balancer::open_can_endpoint(io, "unix:/nonexistent/fastrack/can.sock");
    FAIL() << "expected CanEndpointError";
  } catch (const balancer::CanEndpointError& e) {
    EXPECT_NE(std::string(e.what()).find("unix:/nonexistent/fastrack/can.sock: connect"),
              std::string::npos)
        << e.what();
  }
  try {
    balancer::open_can_endpoint(io, "tcp://127.0.0.1:1");
    FAIL() << "expected CanEndpointError";
  } catch (const balancer::CanEndpointError& e) {
    EXPECT_NE(std::string(e.what()).find("expected socketcan:IFACE or unix:PATH"),
              std::string::npos);
  }
  // Without AF_CAN (this kernel) socket() fails; with it, there is no such interface.
  try {
    balancer::open_can_endpoint(io, "socketcan:nocan9");
    FAIL() << "expected CanEndpointError";
  } catch (const balancer::CanEndpointError& e) {
    const std::string text = e.what();
    EXPECT_EQ(text.rfind("socketcan:nocan9: ", 0), 0U) << text;
    EXPECT_TRUE(text.find("SocketCAN") != std::string::npos ||
                text.find("no such CAN interface") != std::string::npos)
        << text;
  }
}

} // namespace
} // namespace fastrack
