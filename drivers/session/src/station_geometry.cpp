// config::Station (m, ms) -> protocol::BalancerGeometry (seam vectors, ns).
#include <fastrack/session/session_error.hpp>
#include <fastrack/session/station_geometry.hpp>

#include <cmath>

namespace fastrack::session {

namespace {

std::uint8_t node_id(const config::Station& station, int id, const char* what) {
  if (id < 1 || id > 127) { // CiA 301 node ids
    throw SessionError(station.source, 0,
                       std::string("balancer.nodes.") + what + " = " + std::to_string(id) +
                           ": a CANopen node id is 1..127");
  }
  return static_cast<std::uint8_t>(id);
}

} // namespace

protocol::BalancerGeometry balancer_geometry(const config::Station& station) {
  const config::BalancerConfig& b = station.balancer;
  protocol::BalancerGeometry g;
  g.node_length = node_id(station, b.node_length, "length");
  g.node_alpha = node_id(station, b.node_alpha, "alpha");
  g.node_beta = node_id(station, b.node_beta, "beta");
  g.pivot = Vec3(b.pivot[0], b.pivot[1], b.pivot[2]);
  g.length_offset = b.length_offset;
  if (b.counts_per_rev < 2) {
    throw SessionError(station.source, 0, "balancer.counts_per_rev must be at least 2");
  }
  g.counts_per_rev = static_cast<std::uint32_t>(b.counts_per_rev);
  g.sync_period = static_cast<TimeNs>(std::llround(b.sync_period_ms * 1e6));
  g.heartbeat_timeout = static_cast<TimeNs>(std::llround(b.heartbeat_timeout_ms * 1e6));
  return g;
}

} // namespace fastrack::session
