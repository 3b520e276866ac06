// The controller's side of the balancer's CANopen network (wire.md §2) on a CAN
// endpoint: waits for the three encoders to announce themselves, starts them (NMT),
// produces SYNC (unless another producer, e.g. a replay, does), consumes their
// heartbeats, assembles TPDO2 into positions and reports validity changes as events.
// Runs on the caller's io_context; nothing blocks it.
#pragma once

#include <fastrack/balancer/can_endpoint.hpp>
#include <fastrack/core/samples.hpp>
#include <fastrack/protocol/balancer.hpp>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace fastrack::balancer {

struct BalancerNodeParams {
  std::string can = "socketcan:can0";  ///< endpoint, see open_can_endpoint
  protocol::BalancerGeometry geometry; ///< node ids, kinematics, SYNC period, heartbeat timeout
  bool sync_producer = true;           ///< false: SYNC comes from the bus (replay)
  std::chrono::milliseconds check_period{5}; ///< how often validity is re-evaluated
  /// Minimum spacing of repeated NMT starts: longer than a heartbeat period, so a
  /// pre-operational heartbeat sent before our start arrived does not trigger another.
  std::chrono::milliseconds nmt_repeat{500};
  std::chrono::milliseconds reconnect_delay{500}; ///< after the bus went away
};

enum class BalancerEventKind {
  BusUp,        ///< endpoint opened
  BusLost,      ///< endpoint failed; detail names the cause; it is reopened
  NodesStarted, ///< all three announced; NMT start sent
  Valid,        ///< positions may be used again
  Invalid,      ///< validity says why (stale, heartbeat lost, not operational)
};

struct BalancerEvent {
  BalancerEventKind kind = BalancerEventKind::BusUp;
  /// When the condition began, from frame times: last heartbeat + timeout (heartbeat
  /// lost), last position + 3 SYNC periods (stale), the heartbeat's arrival (not
  /// operational), the position's SYNC (valid); otherwise the detection time.
  TimeNs t = 0;
  TimeNs detected = 0; ///< steady clock when the driver noticed (≥ t)
  protocol::Validity validity;
  std::string detail;
};

const char* to_string(BalancerEventKind kind);

struct BalancerHandlers {
  std::function<void(const PositionSample&)> on_position;
  std::function<void(const BalancerEvent&)> on_event;
  /// Every frame received (after filtering) and sent, with its time (for can.log).
  std::function<void(TimeNs, const CanFrame&)> on_rx_frame;
  std::function<void(TimeNs, const CanFrame&)> on_tx_frame;
};

class BalancerNode {
public:
  BalancerNode(boost::asio::io_context& io, BalancerNodeParams params, BalancerHandlers handlers);
  ~BalancerNode();
  BalancerNode(const BalancerNode&) = delete;
  BalancerNode& operator=(const BalancerNode&) = delete;

  /// Opens the endpoint (throws CanEndpointError with a clear message if it cannot) and
  /// starts the timers.
  void start();
  void stop();

  protocol::Validity validity() const { return reported_; }
  const protocol::BalancerAssembler& assembler() const { return assembler_; }
  const CanEndpoint* endpoint() const { return endpoint_.get(); }
  std::uint64_t syncs_sent() const { return syncs_sent_; }
  std::uint64_t nmt_starts_sent() const { return nmt_starts_sent_; }

private:
  void open_endpoint();
  void on_frame(TimeNs t, const CanFrame& frame);
  void on_bus_error(const std::string& cause);
  void maybe_start_nodes(TimeNs now);
  void transmit(TimeNs now, const CanFrame& frame);
  void arm_sync();
  void arm_check();
  void evaluate(TimeNs now);
  TimeNs onset(const protocol::Validity& v, TimeNs now) const;
  void emit(BalancerEventKind kind, TimeNs t, TimeNs detected, std::string detail = {});

  boost::asio::io_context& io_;
  BalancerNodeParams params_;
  BalancerHandlers handlers_;
  protocol::BalancerAssembler assembler_;
  std::unique_ptr<CanEndpoint> endpoint_;
  boost::asio::steady_timer sync_timer_;
  boost::asio::steady_timer check_timer_;
  boost::asio::steady_timer reconnect_timer_;
  std::chrono::steady_clock::time_point next_sync_;
  bool running_ = false;
  TimeNs started_at_ = 0;
  std::array<std::optional<TimeNs>, 3> last_heartbeat_; ///< length, alpha, beta
  std::array<TimeNs, 3> state_since_{};                 ///< arrival of the last state change
  std::optional<TimeNs> last_nmt_;
  protocol::Validity reported_; ///< last validity reported (starts NoPosition)
  std::uint64_t syncs_sent_ = 0;
  std::uint64_t nmt_starts_sent_ = 0;
  std::shared_ptr<int> life_ = std::make_shared<int>(0);
};

} // namespace fastrack::balancer
