#include <fastrack/config/station_model.hpp>
#include <fastrack/teach/taught_station.hpp>

#include <stdexcept>

namespace fastrack::teach {

namespace {

config::Bolt to_bolt(const NamedBolt& n, const config::Bolt& base) {
  config::Bolt b = base;
  b.id = n.id;
  b.position = {n.taught.position.x(), n.taught.position.y(), n.taught.position.z()};
  const Eigen::Vector3d axis = n.taught.axis.normalized();
  b.axis = {axis.x(), axis.y(), axis.z()};
  return b;
}

} // namespace

config::Station taught_station(const config::Station& station, const std::vector<NamedBolt>& taught,
                               const config::Bolt& defaults) {
  config::Station out = station;
  out.bolts.clear();
  out.sequence.clear();
  for (const NamedBolt& n : taught) {
    if (out.bolt_index(n.id) >= 0) {
      throw std::invalid_argument("teach: bolt \"" + n.id + "\" taught twice");
    }
    const int old = station.bolt_index(n.id);
    out.bolts.push_back(
        to_bolt(n, old >= 0 ? station.bolts[static_cast<std::size_t>(old)] : defaults));
    out.sequence.push_back(n.id);
  }
  return out;
}

config::Station reteach(const config::Station& station, const std::vector<NamedBolt>& taught) {
  config::Station out = station;
  for (const NamedBolt& n : taught) {
    const int i = out.bolt_index(n.id);
    if (i < 0) {
      throw std::invalid_argument("teach: the station has no bolt \"" + n.id + "\" to re-teach");
    }
    out.bolts[static_cast<std::size_t>(i)] = to_bolt(n, out.bolts[static_cast<std::size_t>(i)]);
  }
  return out;
}

config::Station tracking_only(const config::Station& station) {
  config::Station out = station;
  out.bolts.clear();
  out.sequence.clear();
  return out;
}

std::unique_ptr<fusion::Tracker> teach_tracker(const config::Station& station,
                                               const std::string& name, int particles) {
  return config::make_station_tracker(tracking_only(station), name, particles);
}

} // namespace fastrack::teach
