// Was the start-up rest in the holder? (holder_start.hpp)
#include <fastrack/fusion/detectors/holder_start.hpp>
#include <fastrack/fusion/detectors/holder_watch.hpp>

#include <algorithm>
#include <cmath>

namespace fastrack::fusion {

bool rest_was_in_holder(const StationModel& station, const Eigen::Vector3d& mean_force,
                        const std::optional<Eigen::Vector3d>& tracked_point) {
  if (!station.holder || mean_force.norm() <= 0.0) {
    return false;
  }
  const HolderModel& holder = *station.holder;
  const double tilt = std::acos(std::clamp(mean_force.z() / mean_force.norm(), -1.0, 1.0));
  const Eigen::Vector3d seated_up = holder.orientation.conjugate() * Eigen::Vector3d::UnitZ();
  const double holder_tilt = std::acos(std::clamp(seated_up.z(), -1.0, 1.0));
  if (std::abs(tilt - holder_tilt) > kHolderStartTiltRad) {
    return false;
  }
  const Eigen::Vector3d seated_point = holder.tip - holder.orientation * station.tip_offset;
  return !tracked_point || (*tracked_point - seated_point).norm() <= HolderWatchParams{}.radius_m;
}

} // namespace fastrack::fusion
