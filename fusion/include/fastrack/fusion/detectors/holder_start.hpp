// Was the start-up rest in the holder? A holder start (thesis §4.4.2) claims the
// tool's pose: the holder's. stationd starts so whenever the station has a holder,
// and a restart may find the tool resting in the operator's hand instead. The rest
// is the holder's when the tool axis's tilt from the vertical is the holder's (the
// turn about that axis, the holder's play φ of (4-29), leaves the tilt alone) and
// the balancer's point is the seated one, within the holder watch's radius.
#pragma once

#include <fastrack/fusion/station_model.hpp>

#include <Eigen/Core>

#include <optional>

namespace fastrack::fusion {

/// Within this of the holder's tilt, rad (choice, 5°): the seat's play and the
/// accelerometer's bias are a degree or two (Rule 4-3's 0.2 m/s² is the finer test
/// of a seating in progress; the testbed's seed 527 rests 1.3° off it); the
/// balancer's point is the sharper test.
inline constexpr double kHolderStartTiltRad = 0.087;

/// `mean_force`: the rest's mean specific force, tool frame. `tracked_point`: the
/// balancer's reading at the rest's end, if one has come (without it the tilt alone
/// decides, as a holder watch without the balancer does). False without a holder.
bool rest_was_in_holder(const StationModel& station, const Eigen::Vector3d& mean_force,
                        const std::optional<Eigen::Vector3d>& tracked_point);

} // namespace fastrack::fusion
