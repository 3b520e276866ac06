// The KF-PF's use of the balancer error estimate (balancer_drift.hpp): the
// particles hold the corrected point (reading − estimate); these keep them
// consistent when the estimate moves, and make the holder and bolt fixes.
#pragma once

#include <fastrack/fusion/detectors/holder_watch.hpp>
#include <fastrack/fusion/station_model.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_params.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_state.hpp>

namespace fastrack::fusion {

/// The latest balancer reading less the estimated error.
Eigen::Vector3d corrected_reading(const KfPfState& state);

/// The tracked point of the tool seated in its holder (the station has one).
Eigen::Vector3d seat_point(const StationModel& station);

/// One balancer reading, dt after the previous one: the estimate runs on, is
/// measured at rest (absolutely once seated), and the particles follow it.
void track_balancer_drift(KfPfState& state, const StationModel& station, const HolderWatch& holder,
                          const Eigen::Vector3d& reading, bool at_rest, double dt);

/// The unambiguous bolt `bolt` was fastened: the joint update of error and
/// orientation, applied to every particle. False when the bolt disagrees with the
/// prediction beyond the gate (nothing changed: use the thesis' full correction).
bool correct_drift_at_bolt(KfPfState& state, const StationModel& station, const KfPfParams& params,
                           BoltIndex bolt);

} // namespace fastrack::fusion
