#include <fastrack/balancer/balancer_station.hpp>
#include <fastrack/session/station_geometry.hpp>

namespace fastrack::balancer {

BalancerNodeParams balancer_node_params(const config::Station& station) {
  BalancerNodeParams params;
  params.can = station.balancer.can;
  params.geometry = session::balancer_geometry(station);
  params.sync_producer = station.balancer.sync_producer;
  return params;
}

} // namespace fastrack::balancer
