// The position-sensor gate of bolt identification (thesis (5-16), (5-17)): the
// balancer's tracked point P sits ‖L‖ from the bolt B the tip is on, whatever
// the tool's orientation, so a bolt is a candidate only where | ‖P − B‖ − ‖L‖ |
// is within the balancer's error (MPSE) plus the part's manufacturing
// uncertainty (MMU). It needs no heading, which is why every position-aided
// tracker applies it before it weighs the candidates its own way.
#pragma once

#include <fastrack/fusion/station_model.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

#include <vector>

namespace fastrack::fusion {

/// (5-16) PSE_n = | ‖P − B_n‖ − ‖L‖ |.
double position_sensor_error(const Eigen::Vector3d& tracked_point, const Eigen::Vector3d& bolt,
                             const Eigen::Vector3d& tip_offset);

/// (5-17) bolts with PSE_n ≤ limit_m (MPSE + MMU), in index order (replaces `out`).
void gate_candidates(const Eigen::Vector3d& tracked_point, const StationModel& station,
                     double limit_m, std::vector<BoltIndex>& out);

} // namespace fastrack::fusion
