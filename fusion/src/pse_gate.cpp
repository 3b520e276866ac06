// The position-sensor gate (5-16), (5-17).
#include <fastrack/fusion/pse_gate.hpp>

#include <cmath>

namespace fastrack::fusion {

double position_sensor_error(const Eigen::Vector3d& tracked_point, const Eigen::Vector3d& bolt,
                             const Eigen::Vector3d& tip_offset) {
  return std::abs((tracked_point - bolt).norm() - tip_offset.norm());
}

void gate_candidates(const Eigen::Vector3d& tracked_point, const StationModel& station,
                     double limit_m, std::vector<BoltIndex>& out) {
  out.clear();
  for (std::size_t n = 0; n < station.bolts.size(); ++n) {
    if (position_sensor_error(tracked_point, station.bolts[n].position, station.tip_offset) <=
        limit_m) {
      out.push_back(static_cast<BoltIndex>(n));
    }
  }
}

} // namespace fastrack::fusion
