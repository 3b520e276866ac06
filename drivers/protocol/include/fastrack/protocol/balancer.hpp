// The string-encoder balancer (wire.md §2): three CiA 406 encoders on CANopen — wire
// length (µm) and the two angles of a cardan gimbal — and the kinematics that turn
// their values into the tracked point, plus the frames that carry them.
#pragma once

#include <fastrack/core/time.hpp>
#include <fastrack/core/vec3.hpp>
#include <fastrack/protocol/can_frame.hpp>

#include <cstdint>

namespace fastrack::protocol {

struct BalancerGeometry {
  std::uint8_t node_length = 0x11;
  std::uint8_t node_alpha = 0x12;         ///< outer gimbal axis, about X
  std::uint8_t node_beta = 0x13;          ///< inner gimbal axis, about Y
  Vec3 pivot{0.0, 0.0, 2.0};              ///< P0, m, fixed frame (Z up)
  double length_offset = 0.0;             ///< m, added to the encoder's length
  std::uint32_t counts_per_rev = 65536;   ///< object 0x6001
  TimeNs sync_period = 10'000'000;        ///< 10 ms
  TimeNs heartbeat_timeout = 300'000'000; ///< 300 ms
};

/// The three encoder values (object 0x6004 of each node).
struct BalancerRaw {
  std::uint32_t length_um = 0;
  std::uint32_t alpha_counts = 0;
  std::uint32_t beta_counts = 0;
};

/// Encoder counts read as a signed angle in (−π, π] rad (counts taken mod counts_per_rev).
double counts_to_angle(std::uint32_t counts, std::uint32_t counts_per_rev);
/// Angle (any value, wrapped) -> counts in [0, counts_per_rev), rounded to the nearest count.
std::uint32_t angle_to_counts(double angle_rad, std::uint32_t counts_per_rev);

/// wire.md §2: d = (−sin β, sin α cos β, −cos α cos β), P = P0 + (L + length_offset)·d.
Vec3 cardan_position(const BalancerGeometry& geometry, std::uint32_t length_um,
                     std::uint32_t alpha_counts, std::uint32_t beta_counts);
inline Vec3 cardan_position(const BalancerGeometry& geometry, const BalancerRaw& raw) {
  return cardan_position(geometry, raw.length_um, raw.alpha_counts, raw.beta_counts);
}
/// The inverse, for the simulator: β = asin(−d_x) in [−90°, 90°], α = atan2(d_y, −d_z),
/// values rounded to 1 µm / 1 count. Throws std::domain_error when p is at the pivot or
/// needs a negative or out-of-range encoder length.
BalancerRaw cardan_inverse(const BalancerGeometry& geometry, const Vec3& p);

// CANopen ids (CiA 301).
inline constexpr std::uint32_t kNmtId = 0x000;
inline constexpr std::uint32_t kSyncId = 0x080;
inline constexpr std::uint32_t kTpdo2Base = 0x280;
inline constexpr std::uint32_t kHeartbeatBase = 0x700;

/// NMT state byte of a boot-up / heartbeat message.
enum class NmtState : std::uint8_t {
  BootUp = 0x00,
  Stopped = 0x04,
  Operational = 0x05,
  PreOperational = 0x7F,
  Unknown = 0xFF, ///< nothing heard from the node yet (not a wire value)
};

CanFrame make_sync();                                        ///< 080# (DLC 0)
CanFrame make_nmt_start(std::uint8_t node = 0);              ///< 000#01nn (0 = all nodes)
CanFrame make_heartbeat(std::uint8_t node, NmtState state);  ///< 7nn#SS
CanFrame make_tpdo2(std::uint8_t node, std::uint32_t value); ///< 28n# u32 LE

} // namespace fastrack::protocol

// The CANopen state machine that turns these frames into positions.
#include <fastrack/protocol/balancer_assembler.hpp> // IWYU pragma: export
