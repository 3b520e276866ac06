// The controller's view of the balancer's CANopen traffic, as a pure state machine:
// frames in (with their time), positions out. Tracks boot-up / heartbeat / NMT state
// per node, pairs the three TPDO2 with the SYNC they answer, and tells whether the
// position may be used (wire.md §2). No allocation, no clock: time comes with the frame.
#pragma once

#include <fastrack/core/samples.hpp>
#include <fastrack/protocol/balancer.hpp>
#include <fastrack/protocol/can_frame.hpp>

#include <array>
#include <cstdint>
#include <optional>

namespace fastrack::protocol {

/// Why a position may or may not be used now; `node` names the culprit (0 if none).
struct Validity {
  enum class Status : std::uint8_t {
    Valid,
    NoPosition,     ///< no complete SYNC cycle yet
    Stale,          ///< last good position older than 3 SYNC periods
    HeartbeatLost,  ///< no heartbeat from `node` for heartbeat_timeout (or never)
    NotOperational, ///< `node` reports a state other than operational
  };
  Status status = Status::NoPosition;
  std::uint8_t node = 0;
  bool ok() const { return status == Status::Valid; }
};

const char* to_string(Validity::Status status);

class BalancerAssembler {
public:
  struct Counters {
    std::uint64_t syncs = 0;
    std::uint64_t positions = 0;         ///< complete cycles emitted
    std::uint64_t incomplete_cycles = 0; ///< a SYNC followed by fewer than three TPDO2
    std::uint64_t orphan_tpdos = 0;      ///< TPDO2 before any SYNC, repeated, or too short
    std::uint64_t heartbeats = 0;
    std::uint64_t other_frames = 0;
  };

  explicit BalancerAssembler(const BalancerGeometry& geometry);

  /// Feeds one frame received at t. Returns the position when this frame completes the
  /// three TPDO2 of the current SYNC; its t is the SYNC's time and `valid` is check(t).ok().
  std::optional<PositionSample> on_frame(TimeNs t, const CanFrame& frame);

  /// Every node has announced itself (boot-up, or a heartbeat if it was already running).
  bool all_booted() const;
  NmtState state(std::uint8_t node) const; ///< Unknown for a node not in the geometry
  Validity check(TimeNs now) const;

  std::optional<PositionSample> last_position() const { return last_; }
  const Counters& counters() const { return counters_; }
  const BalancerGeometry& geometry() const { return geometry_; }

private:
  struct NodeState {
    std::uint8_t id = 0;
    NmtState state = NmtState::Unknown;
    bool seen = false;
    TimeNs last_heartbeat = 0;
    bool have_value = false; ///< TPDO2 received since the current SYNC
    std::uint32_t value = 0;
  };
  int index_of(std::uint8_t node) const;

  BalancerGeometry geometry_;
  std::array<NodeState, 3> nodes_; ///< length, alpha, beta
  bool have_sync_ = false;
  bool cycle_done_ = false;
  TimeNs sync_t_ = 0;
  std::optional<PositionSample> last_;
  Counters counters_;
};

} // namespace fastrack::protocol
