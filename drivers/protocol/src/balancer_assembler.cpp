// CANopen balancer state machine (wire.md §2; CiA 301 NMT / SYNC / PDO conventions).
#include <fastrack/protocol/balancer_assembler.hpp>

namespace fastrack::protocol {

const char* to_string(Validity::Status status) {
  switch (status) {
  case Validity::Status::Valid:
    return "valid";
  case Validity::Status::NoPosition:
    return "no position yet";
  case Validity::Status::Stale:
    return "position stale";
  case Validity::Status::HeartbeatLost:
    return "heartbeat lost";
  case Validity::Status::NotOperational:
    return "node not operational";
  }
  return "?";
}

BalancerAssembler::BalancerAssembler(const BalancerGeometry& geometry)
    : geometry_(geometry) {
  nodes_[0].id = geometry.node_length;
  nodes_[1].id = geometry.node_alpha;
  nodes_[2].id = geometry.node_beta;
}

int BalancerAssembler::index_of(std::uint8_t node) const {
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].id == node) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

std::optional<PositionSample> BalancerAssembler::on_frame(TimeNs t, const CanFrame& frame) {
  if (frame.extended || frame.error || frame.rtr) {
    ++counters_.other_frames;
    return std::nullopt;
  }
  if (frame.id == kSyncId && frame.dlc == 0) {
    if (have_sync_ && !cycle_done_) {
      ++counters_.incomplete_cycles;
    }
    ++counters_.syncs;
    have_sync_ = true;
    cycle_done_ = false;
    sync_t_ = t;
    for (NodeState& n : nodes_) {
      n.have_value = false;
    }
    return std::nullopt;
  }
  const std::uint32_t function = frame.id & 0x780U; // CiA 301: function code, 4 bits
  const auto node = static_cast<std::uint8_t>(frame.id & 0x7FU);
  const int k = index_of(node);
  if (function == kHeartbeatBase && frame.dlc == 1 && k >= 0) {
    NodeState& n = nodes_[static_cast<std::size_t>(k)];
    ++counters_.heartbeats;
    n.seen = true;
    n.last_heartbeat = t;
    switch (frame.data[0] & 0x7FU) { // bit 7 is the toggle bit of node guarding
    case 0x00:
      n.state = NmtState::BootUp;
      break;
    case 0x04:
      n.state = NmtState::Stopped;
      break;
    case 0x05:
      n.state = NmtState::Operational;
      break;
    case 0x7F:
      n.state = NmtState::PreOperational;
      break;
    default:
      n.state = NmtState::Unknown;
      break;
    }
    return std::nullopt;
  }
  if (function == kTpdo2Base && k >= 0) {
    NodeState& n = nodes_[static_cast<std::size_t>(k)];
    if (!have_sync_ || cycle_done_ || n.have_value || frame.dlc < 4) {
      ++counters_.orphan_tpdos;
      return std::nullopt;
    }
    n.value = std::uint32_t{frame.data[0]} | (std::uint32_t{frame.data[1]} << 8U) |
              (std::uint32_t{frame.data[2]} << 16U) | (std::uint32_t{frame.data[3]} << 24U);
    n.have_value = true;
    for (const NodeState& m : nodes_) {
      if (!m.have_value) {
        return std::nullopt;
      }
    }
    cycle_done_ = true;
    ++counters_.positions;
    PositionSample s;
    s.t = sync_t_;
    s.raw_length = nodes_[0].value;
    s.raw_alpha = nodes_[1].value;
    s.raw_beta = nodes_[2].value;
    s.p = cardan_position(geometry_, s.raw_length, s.raw_alpha, s.raw_beta);
    last_ = s;
    s.valid = check(t).ok();
    last_->valid = s.valid;
    return s;
  }
  ++counters_.other_frames;
  return std::nullopt;
}

bool BalancerAssembler::all_booted() const {
  for (const NodeState& n : nodes_) {
    if (!n.seen) {
      return false;
    }
  }
  return true;
}

NmtState BalancerAssembler::state(std::uint8_t node) const {
  const int k = index_of(node);
  return k < 0 ? NmtState::Unknown : nodes_[static_cast<std::size_t>(k)].state;
}

Validity BalancerAssembler::check(TimeNs now) const {
  for (const NodeState& n : nodes_) {
    if (!n.seen || now - n.last_heartbeat > geometry_.heartbeat_timeout) {
      return {Validity::Status::HeartbeatLost, n.id};
    }
  }
  for (const NodeState& n : nodes_) {
    if (n.state != NmtState::Operational) {
      return {Validity::Status::NotOperational, n.id};
    }
  }
  if (!last_) {
    return {Validity::Status::NoPosition, 0};
  }
  if (now - last_->t > 3 * geometry_.sync_period) {
    return {Validity::Status::Stale, 0};
  }
  return {Validity::Status::Valid, 0};
}

} // namespace fastrack::protocol
