#include <fastrack/balancer/balancer_node.hpp>
#include <fastrack/core/host_clock.hpp>

#include <boost/asio/post.hpp>

#include <algorithm>
#include <cstdio>

namespace fastrack::balancer {
namespace {

constexpr std::uint32_t kNodeIdMask = 0x7F;
constexpr std::uint32_t kFunctionMask = 0x780; ///< CiA 301 function code bits of an 11-bit id

std::string node_text(const protocol::Validity& v) {
  std::string text = protocol::to_string(v.status);
  if (v.node != 0) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", v.node);
    text += std::string(" (node ") + hex + ")";
  }
  return text;
}

} // namespace

const char* to_string(BalancerEventKind kind) {
  switch (kind) {
  case BalancerEventKind::BusUp:
    return "bus up";
  case BalancerEventKind::BusLost:
    return "bus lost";
  case BalancerEventKind::NodesStarted:
    return "nodes started";
  case BalancerEventKind::Valid:
    return "valid";
  case BalancerEventKind::Invalid:
    return "invalid";
  }
  return "?";
}

BalancerNode::BalancerNode(boost::asio::io_context& io, BalancerNodeParams params,
                           BalancerHandlers handlers)
    : io_(io)
    , params_(std::move(params))
    , handlers_(std::move(handlers))
    , assembler_(params_.geometry)
    , sync_timer_(io)
    , check_timer_(io)
    , reconnect_timer_(io) {}

BalancerNode::~BalancerNode() {
  stop();
  life_.reset();
}

void BalancerNode::start() {
  if (running_) {
    return;
  }
  started_at_ = host_clock::now();
  open_endpoint(); // throws CanEndpointError: a wrong endpoint is a start-up error
  running_ = true;
  if (params_.sync_producer) {
    next_sync_ =
        std::chrono::steady_clock::now() + std::chrono::nanoseconds(params_.geometry.sync_period);
    arm_sync();
  }
  arm_check();
}

void BalancerNode::stop() {
  running_ = false;
  sync_timer_.cancel();
  check_timer_.cancel();
  reconnect_timer_.cancel();
  if (endpoint_) {
    endpoint_->close();
    endpoint_.reset();
  }
}

void BalancerNode::open_endpoint() {
  auto endpoint = open_can_endpoint(io_, params_.can);
  const auto& g = params_.geometry;
  std::vector<CanFilter> filters{{protocol::kSyncId, 0x7FF}};
  for (const std::uint8_t node : {g.node_length, g.node_alpha, g.node_beta}) {
    filters.push_back({protocol::kHeartbeatBase + node, 0x7FF});
    filters.push_back({protocol::kTpdo2Base + node, 0x7FF});
  }
  endpoint->set_filters(std::move(filters));
  endpoint->start([this](TimeNs t, const CanFrame& frame) { on_frame(t, frame); },
                  [this](const std::string& cause) { on_bus_error(cause); });
  endpoint_ = std::move(endpoint);
  emit(BalancerEventKind::BusUp, host_clock::now(), host_clock::now(), params_.can);
}

void BalancerNode::on_bus_error(const std::string& cause) {
  const TimeNs now = host_clock::now();
  emit(BalancerEventKind::BusLost, now, now, cause);
  // Not destroyed inside its own completion handler: post the reset.
  boost::asio::post(io_, [this, alive = std::weak_ptr<int>(life_)] {
    if (alive.expired()) {
      return;
    }
    endpoint_.reset();
    if (!running_) {
      return;
    }
    reconnect_timer_.expires_after(params_.reconnect_delay);
    reconnect_timer_.async_wait([this, alive](const boost::system::error_code& ec) {
      if (ec || alive.expired() || !running_) {
        return;
      }
      try {
        open_endpoint();
      } catch (const CanEndpointError& e) {
        on_bus_error(e.what());
      }
    });
  });
}

void BalancerNode::on_frame(TimeNs t, const CanFrame& frame) {
  if (handlers_.on_rx_frame) {
    handlers_.on_rx_frame(t, frame);
  }
  const auto& g = params_.geometry;
  if ((frame.id & kFunctionMask) == protocol::kHeartbeatBase && frame.dlc >= 1) {
    const auto node = static_cast<std::uint8_t>(frame.id & kNodeIdMask);
    const std::array<std::uint8_t, 3> ids{g.node_length, g.node_alpha, g.node_beta};
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (ids[i] == node) {
        if (assembler_.state(node) != static_cast<protocol::NmtState>(frame.data[0])) {
          state_since_[i] = t;
        }
        last_heartbeat_[i] = t;
      }
    }
  }
  const auto position = assembler_.on_frame(t, frame);
  maybe_start_nodes(t);
  if (position && handlers_.on_position) {
    handlers_.on_position(*position);
  }
  evaluate(t);
}

// CiA 301: a node boots into pre-operational and sends its boot-up message; the
// master starts it with NMT. A node that reboots later (boot-up, then 7F) is
// started again; a node stopped on purpose (04) is left alone and reported.
void BalancerNode::maybe_start_nodes(TimeNs now) {
  if (!assembler_.all_booted()) {
    return;
  }
  const auto& g = params_.geometry;
  bool waiting = false;
  for (const std::uint8_t node : {g.node_length, g.node_alpha, g.node_beta}) {
    const auto s = assembler_.state(node);
    waiting = waiting || s == protocol::NmtState::BootUp || s == protocol::NmtState::PreOperational;
  }
  const TimeNs repeat = std::chrono::nanoseconds(params_.nmt_repeat).count();
  if (!waiting || (last_nmt_ && now - *last_nmt_ < repeat)) {
    return;
  }
  transmit(now, protocol::make_nmt_start(0));
  last_nmt_ = now;
  ++nmt_starts_sent_;
  emit(BalancerEventKind::NodesStarted, now, now);
}

void BalancerNode::transmit(TimeNs now, const CanFrame& frame) {
  if (!endpoint_) {
    return;
  }
  endpoint_->send(frame);
  if (handlers_.on_tx_frame) {
    handlers_.on_tx_frame(now, frame);
  }
}

void BalancerNode::arm_sync() {
  sync_timer_.expires_at(next_sync_);
  sync_timer_.async_wait(
      [this, alive = std::weak_ptr<int>(life_)](const boost::system::error_code& ec) {
        if (ec || alive.expired() || !running_) {
          return;
        }
        const TimeNs now = host_clock::now();
        if (endpoint_) {
          const CanFrame sync = protocol::make_sync();
          transmit(now, sync);
          ++syncs_sent_;
          // The bus does not echo our own frame back: the assembler hears it here.
          assembler_.on_frame(now, sync);
        }
        // Absolute schedule (no drift); after a stall, skip the missed SYNCs.
        const auto period = std::chrono::nanoseconds(params_.geometry.sync_period);
        next_sync_ += period;
        const auto wall = std::chrono::steady_clock::now();
        if (next_sync_ < wall) {
          next_sync_ = wall + period;
        }
        arm_sync();
      });
}

void BalancerNode::arm_check() {
  check_timer_.expires_after(params_.check_period);
  check_timer_.async_wait(
      [this, alive = std::weak_ptr<int>(life_)](const boost::system::error_code& ec) {
        if (ec || alive.expired() || !running_) {
          return;
        }
        evaluate(host_clock::now());
        arm_check();
      });
}

TimeNs BalancerNode::onset(const protocol::Validity& v, TimeNs now) const {
  const auto& g = params_.geometry;
  const std::array<std::uint8_t, 3> ids{g.node_length, g.node_alpha, g.node_beta};
  const auto index = std::find(ids.begin(), ids.end(), v.node) - ids.begin();
  const bool known = index >= 0 && index < 3;
  TimeNs t = now;
  switch (v.status) {
  case protocol::Validity::Status::HeartbeatLost:
    if (known) {
      const auto& last = last_heartbeat_[static_cast<std::size_t>(index)];
      t = (last ? *last : started_at_) + g.heartbeat_timeout;
    }
    break;
  case protocol::Validity::Status::Stale:
    if (const auto p = assembler_.last_position()) {
      t = p->t + 3 * g.sync_period;
    }
    break;
  case protocol::Validity::Status::NotOperational:
    if (known) {
      t = state_since_[static_cast<std::size_t>(index)];
    }
    break;
  case protocol::Validity::Status::Valid:
    if (const auto p = assembler_.last_position()) {
      t = p->t;
    }
    break;
  case protocol::Validity::Status::NoPosition:
    break;
  }
  return std::min(t, now);
}

void BalancerNode::evaluate(TimeNs now) {
  const protocol::Validity v = assembler_.check(now);
  if (v.status == reported_.status && v.node == reported_.node) {
    return;
  }
  reported_ = v;
  if (v.status == protocol::Validity::Status::NoPosition) {
    return; // nothing was ever valid: not a change worth an event
  }
  BalancerEvent event;
  event.kind = v.ok() ? BalancerEventKind::Valid : BalancerEventKind::Invalid;
  event.t = onset(v, now);
  event.detected = now;
  event.validity = v;
  event.detail = node_text(v);
  if (handlers_.on_event) {
    handlers_.on_event(event);
  }
}

void BalancerNode::emit(BalancerEventKind kind, TimeNs t, TimeNs detected, std::string detail) {
  if (handlers_.on_event) {
    BalancerEvent event;
    event.kind = kind;
    event.t = t;
    event.detected = detected;
    event.validity = reported_;
    event.detail = std::move(detail);
    handlers_.on_event(event);
  }
}

} // namespace fastrack::balancer
