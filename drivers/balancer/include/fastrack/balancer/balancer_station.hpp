// Balancer node parameters from a station file's [balancer] section (wire.md §5).
#pragma once

#include <fastrack/balancer/balancer_node.hpp>
#include <fastrack/config/station.hpp>

namespace fastrack::balancer {

/// Endpoint, geometry (session::balancer_geometry), SYNC producer and heartbeat timeout
/// from [balancer]. Throws session::SessionError naming the station file on bad node ids.
BalancerNodeParams balancer_node_params(const config::Station& station);

} // namespace fastrack::balancer
