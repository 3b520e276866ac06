// Cardan kinematics of the balancer and its CANopen frames (wire.md §2).
#include <fastrack/protocol/balancer.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace fastrack::protocol {

double counts_to_angle(std::uint32_t counts, std::uint32_t counts_per_rev) {
  if (counts_per_rev < 2) {
    throw std::invalid_argument("counts_to_angle: counts_per_rev must be at least 2");
  }
  // Signed in (−cpr/2, cpr/2] so the angle lies in (−180°, 180°].
  const auto cpr = static_cast<std::int64_t>(counts_per_rev);
  std::int64_t c = static_cast<std::int64_t>(counts % counts_per_rev);
  if (2 * c > cpr) {
    c -= cpr;
  }
  return 2.0 * std::numbers::pi * static_cast<double>(c) / static_cast<double>(cpr);
}

std::uint32_t angle_to_counts(double angle_rad, std::uint32_t counts_per_rev) {
  if (counts_per_rev < 2) {
    throw std::invalid_argument("angle_to_counts: counts_per_rev must be at least 2");
  }
  const auto cpr = static_cast<std::int64_t>(counts_per_rev);
  const auto c = static_cast<std::int64_t>(
      std::llround(angle_rad / (2.0 * std::numbers::pi) * static_cast<double>(counts_per_rev)));
  return static_cast<std::uint32_t>(((c % cpr) + cpr) % cpr);
}

Vec3 cardan_position(const BalancerGeometry& geometry, std::uint32_t length_um,
                     std::uint32_t alpha_counts, std::uint32_t beta_counts) {
  const double alpha = counts_to_angle(alpha_counts, geometry.counts_per_rev);
  const double beta = counts_to_angle(beta_counts, geometry.counts_per_rev);
  const double length = static_cast<double>(length_um) * 1e-6 + geometry.length_offset;
  // wire.md §2: outer axis X by α, inner axis Y by β.
  const Vec3 d(-std::sin(beta), std::sin(alpha) * std::cos(beta),
               -std::cos(alpha) * std::cos(beta));
  return geometry.pivot + length * d;
}

BalancerRaw cardan_inverse(const BalancerGeometry& geometry, const Vec3& p) {
  const Vec3 v = p - geometry.pivot;
  const double r = v.norm();
  if (!(r > 1e-9)) {
    throw std::domain_error("cardan_inverse: point at the pivot has no wire direction");
  }
  const double length_m = r - geometry.length_offset;
  const double length_um = std::round(length_m * 1e6);
  if (!(length_um >= 0.0) || length_um > 4294967295.0) {
    throw std::domain_error("cardan_inverse: wire length out of the encoder's range");
  }
  const Vec3 d = (1.0 / r) * v;
  const double beta = std::asin(std::clamp(-d.x(), -1.0, 1.0));
  const double alpha = std::atan2(d.y(), -d.z());
  BalancerRaw raw;
  raw.length_um = static_cast<std::uint32_t>(length_um);
  raw.alpha_counts = angle_to_counts(alpha, geometry.counts_per_rev);
  raw.beta_counts = angle_to_counts(beta, geometry.counts_per_rev);
  return raw;
}

CanFrame make_sync() {
  CanFrame f;
  f.id = kSyncId;
  f.dlc = 0;
  return f;
}

CanFrame make_nmt_start(std::uint8_t node) {
  CanFrame f;
  f.id = kNmtId;
  f.dlc = 2;
  f.data[0] = 0x01; // CiA 301 NMT command "start remote node"
  f.data[1] = node;
  return f;
}

CanFrame make_heartbeat(std::uint8_t node, NmtState state) {
  CanFrame f;
  f.id = kHeartbeatBase + node;
  f.dlc = 1;
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

CanFrame make_tpdo2(std::uint8_t node, std::uint32_t value) {
  CanFrame f;
  f.id = kTpdo2Base + node;
  f.dlc = 4;
  for (std::size_t i = 0; i < 4; ++i) { // CANopen is little-endian
    f.data[i] = static_cast<std::uint8_t>(value >> (8U * i));
  }
  return f;
}

} // namespace fastrack::protocol
