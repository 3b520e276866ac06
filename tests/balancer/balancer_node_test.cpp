// The balancer node logic against three simulated encoders, both on a `fastrack vcan`
// bus (child process) over real SOCK_SEQPACKET sockets.
#include "devices_testkit.hpp"

#include <fastrack/balancer/balancer_node.hpp>
#include <fastrack/config/station.hpp>

#include <boost/asio/steady_timer.hpp>
#include <gtest/gtest.h>

namespace fastrack {
namespace {

using balancer::CanFrame;
using protocol::NmtState;
using Status = protocol::Validity::Status;

constexpr TimeNs kMs = 1'000'000;

/// Three CiA 406 encoders: boot-up, heartbeat every 100 ms, NMT start -> operational,
/// TPDO2 after every SYNC while operational.
struct SimulatedEncoders {
  SimulatedEncoders(boost::asio::io_context& io, const std::string& spec,
                    const protocol::BalancerGeometry& g)
      : geometry(g)
      , bus(balancer::open_can_endpoint(io, spec))
      , timer(io) {
    bus->start([this](TimeNs, const CanFrame& f) { on_frame(f); }, nullptr);
  }
  void boot() {
    for (const std::uint8_t id : ids()) {
      send(protocol::make_heartbeat(id, NmtState::BootUp));
    }
    beat();
  }
  std::array<std::uint8_t, 3> ids() const {
    return {geometry.node_length, geometry.node_alpha, geometry.node_beta};
  }
  void on_frame(const CanFrame& f) {
    if (f.id == protocol::kNmtId && f.dlc == 2 && f.data[0] == 0x01) {
      ++nmt_starts;
      for (auto& s : state) {
        if (s == NmtState::PreOperational || s == NmtState::BootUp) {
          s = NmtState::Operational;
        }
      }
    } else if (f.id == protocol::kSyncId && tpdo) {
      const auto raw = protocol::cardan_inverse(geometry, position);
      const std::array<std::uint32_t, 3> values{raw.length_um, raw.alpha_counts, raw.beta_counts};
      for (std::size_t i = 0; i < 3; ++i) {
        if (state[i] == NmtState::Operational) {
          send(protocol::make_tpdo2(ids()[i], values[i]));
        }
      }
    }
  }
  void beat() {
    for (std::size_t i = 0; i < 3; ++i) {
      if (heartbeat[i]) {
        sent_heartbeat[i] = testkit::steady_now();
        send(protocol::make_heartbeat(
            ids()[i], state[i] == NmtState::BootUp ? NmtState::PreOperational : state[i]));
      }
    }
    timer.expires_after(std::chrono::milliseconds(100));
    timer.async_wait([this](const boost::system::error_code& ec) {
      if (!ec) {
        beat();
      }
    });
  }
  void send(const CanFrame& f) { bus->send(f); }

  protocol::BalancerGeometry geometry;
  std::unique_ptr<balancer::CanEndpoint> bus;
  boost::asio::steady_timer timer;
  std::array<NmtState, 3> state{NmtState::BootUp, NmtState::BootUp, NmtState::BootUp};
  std::array<bool, 3> heartbeat{true, true, true};
  std::array<TimeNs, 3> sent_heartbeat{};
  bool tpdo = true;
  int nmt_starts = 0;
  Vec3 position{0.30, -0.20, 0.90};
};

struct BusHarness {
  testkit::TempDir dir;
  std::filesystem::path sock = dir / "can.sock";
  testkit::ChildProcess vcan{{"vcan", "--quiet", sock.string()}, dir / "out", dir / "err"};
  boost::asio::io_context io;
  protocol::BalancerGeometry geometry;
  std::unique_ptr<SimulatedEncoders> encoders;
  std::unique_ptr<balancer::BalancerNode> node;
  std::vector<PositionSample> positions;
  std::vector<balancer::BalancerEvent> events;
  std::array<TimeNs, 3> heartbeat_arrival{}; ///< last heartbeat of each node, as the node heard it

  BusHarness() {
    if (!testkit::wait_for_path(sock)) {
      throw std::runtime_error("vcan did not start: " + vcan.stderr_text());
    }
    geometry.pivot = {0.1, 0.2, 2.2};
    // The station's consumer time (issue 12: short enough for tool off ≤ 300 ms).
    geometry.heartbeat_timeout =
        static_cast<TimeNs>(config::BalancerConfig{}.heartbeat_timeout_ms * 1e6);
    const std::string spec = "unix:" + sock.string();
    encoders = std::make_unique<SimulatedEncoders>(io, spec, geometry);
    balancer::BalancerNodeParams params;
    params.can = spec;
    params.geometry = geometry;
    params.sync_producer = true;
    balancer::BalancerHandlers handlers;
    handlers.on_position = [this](const PositionSample& p) { positions.push_back(p); };
    handlers.on_event = [this](const balancer::BalancerEvent& e) { events.push_back(e); };
    handlers.on_rx_frame = [this](TimeNs t, const CanFrame& f) {
      for (std::size_t i = 0; i < 3; ++i) {
        if (f.id == protocol::kHeartbeatBase + encoders->ids()[i]) {
          heartbeat_arrival[i] = t;
        }
      }
    };
    node = std::make_unique<balancer::BalancerNode>(io, params, handlers);
    node->start();
  }
  /// The first Invalid event of this kind since events[from] (start-up has its own).
  const balancer::BalancerEvent* invalid_since(std::size_t from, Status status,
                                               std::uint8_t node_id = 0) const {
    for (std::size_t i = from; i < events.size(); ++i) {
      const auto& e = events[i];
      if (e.kind == balancer::BalancerEventKind::Invalid && e.validity.status == status &&
          (node_id == 0 || e.validity.node == node_id)) {
        return &e;
      }
    }
    return nullptr;
  }
  bool valid_since(std::size_t from) const {
    return events.size() > from && events.back().kind == balancer::BalancerEventKind::Valid;
  }
  bool valid_now() const { return valid_since(0); }
  bool become_valid() {
    encoders->boot();
    return testkit::run_until(
        io, [&] { return valid_now() && positions.size() >= 10 && positions.back().valid; });
  }
};

TEST(BalancerNode, BootsTheNodesAndAssemblesPositionsFromTpdo2) {
  BusHarness h;
  ASSERT_TRUE(h.become_valid());
  EXPECT_GE(h.encoders->nmt_starts, 1);
  EXPECT_GE(h.node->syncs_sent(), 10U);
  const auto started = std::count_if(h.events.begin(), h.events.end(), [](const auto& e) {
    return e.kind == balancer::BalancerEventKind::NodesStarted;
  });
  EXPECT_EQ(started, 1);
  const auto& p = h.positions.back();
  EXPECT_TRUE(p.valid);
  // 1 µm length steps, 2π/65536 angle steps at ~1.3 m: 0.13 mm at most.
  EXPECT_LT((p.p - h.encoders->position).norm(), 2e-4)
      << p.p.x() << ' ' << p.p.y() << ' ' << p.p.z();
  EXPECT_EQ(p.p, protocol::cardan_position(h.geometry, p.raw_length, p.raw_alpha, p.raw_beta));
  for (std::size_t i = 1; i < h.positions.size(); ++i) {
    EXPECT_GT(h.positions[i].t, h.positions[i - 1].t);
  }
}

TEST(BalancerNode, LostHeartbeatMakesThePositionInvalidAfterTheConsumerTime) {
  BusHarness h;
  ASSERT_TRUE(h.become_valid());
  const std::size_t mark = h.events.size();
  h.encoders->heartbeat[1] = false; // alpha goes silent, its TPDO2 keep coming
  ASSERT_TRUE(testkit::run_until(
      h.io, [&] { return h.invalid_since(mark, Status::HeartbeatLost, 0x12) != nullptr; }));
  const auto* e = h.invalid_since(mark, Status::HeartbeatLost, 0x12);
  const TimeNs last_sent = h.encoders->sent_heartbeat[1];
  const TimeNs last_heard = h.heartbeat_arrival[1];
  const TimeNs delivery = last_heard - last_sent;
  ASSERT_GE(delivery, 0);
  // Invalid exactly when the last heartbeat is the consumer time old, counted from the frames.
  const TimeNs consumer = h.geometry.heartbeat_timeout;
  EXPECT_LE(e->t - last_heard, consumer);
  EXPECT_GE(e->t - last_heard, consumer - kMs);
  EXPECT_LE(e->t - last_sent, consumer + delivery);
  EXPECT_GE(e->detected, e->t);
  std::cout << "heartbeat lost: reported " << seconds(e->t - last_sent) * 1e3
            << " ms after the last heartbeat was sent, noticed "
            << seconds(e->detected - e->t) * 1e3 << " ms after that\n";

  const std::size_t lost = h.events.size();
  h.encoders->heartbeat[1] = true; // back: valid again
  ASSERT_TRUE(testkit::run_until(h.io, [&] { return h.valid_since(lost); }));
}

TEST(BalancerNode, MissingTpdoMakesThePositionStale) {
  BusHarness h;
  ASSERT_TRUE(h.become_valid());
  const std::size_t mark = h.events.size();
  h.encoders->tpdo = false;
  ASSERT_TRUE(
      testkit::run_until(h.io, [&] { return h.invalid_since(mark, Status::Stale) != nullptr; }));
  const auto* e = h.invalid_since(mark, Status::Stale);
  // Older than 3 SYNC periods (30 ms) after the last complete cycle.
  EXPECT_EQ(e->t - h.positions.back().t, 3 * h.geometry.sync_period);
  EXPECT_GE(e->detected, e->t);
  const auto count = h.positions.size();
  const std::size_t stale = h.events.size();
  h.encoders->tpdo = true;
  ASSERT_TRUE(testkit::run_until(h.io, [&] { return h.valid_since(stale); }));
  EXPECT_GT(h.positions.size(), count);
}

TEST(BalancerNode, NodeNotOperationalIsInvalidAndARebootedNodeIsStartedAgain) {
  BusHarness h;
  ASSERT_TRUE(h.become_valid());
  const int starts = h.encoders->nmt_starts;
  const std::size_t mark = h.events.size();
  h.encoders->state[2] = NmtState::Stopped; // beta: 04
  ASSERT_TRUE(testkit::run_until(
      h.io, [&] { return h.invalid_since(mark, Status::NotOperational, 0x13) != nullptr; }));
  const auto* e = h.invalid_since(mark, Status::NotOperational, 0x13);
  EXPECT_EQ(e->t, h.heartbeat_arrival[2]);   // the heartbeat that said so
  EXPECT_EQ(h.encoders->nmt_starts, starts); // a stopped node is not restarted
  const std::size_t stopped = h.events.size();

  // Beta reboots: boot-up, then pre-operational heartbeats; the node starts it again.
  h.encoders->state[2] = NmtState::BootUp;
  h.encoders->send(protocol::make_heartbeat(0x13, NmtState::BootUp));
  ASSERT_TRUE(testkit::run_until(h.io, [&] { return h.valid_since(stopped); }));
  EXPECT_GT(h.encoders->nmt_starts, starts);
}

} // namespace
} // namespace fastrack
