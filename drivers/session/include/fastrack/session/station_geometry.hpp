// The balancer geometry of a loaded station (config::BalancerConfig, m / ms) in the
// protocol's terms (BalancerGeometry, seam vectors / ns).
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/protocol/balancer.hpp>

namespace fastrack::session {

/// Throws SessionError(station file) for node ids outside 1..127 or counts_per_rev < 2.
protocol::BalancerGeometry balancer_geometry(const config::Station& station);

} // namespace fastrack::session
