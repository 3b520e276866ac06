// Re-anchoring a tracker's orientation to the seated holder pose (thesis §4.4.2:
// "when the tool is on the tool holder, both the calculated position and
// orientation of the tool are corrected"; (4-30)). The position stays with the
// balancer, which measures it every 10 ms.
#pragma once

#include <fastrack/fusion/detectors/holder_watch.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_params.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_state.hpp>
#include <fastrack/fusion/trackers/tracker_ekf.hpp>

#include <Eigen/Core>

namespace fastrack::fusion {

/// The KF-PF's view for HolderWatch: its Rule 6-4 state and quiet mean, the balancer.
/// `rate`: this sample's bias-corrected rate, `force`: its specific force (tool frame).
HolderInputs kfpf_holder_inputs(const KfPfState& st, const Eigen::Vector3d& rate,
                                const Eigen::Vector3d& force, TimeNs t);

/// Every particle re-seeded around the holder pose, φ spread by phi_sigma about the tool
/// z-axis (the holder's play) and the tilt by tilt_sigma; weights equal, the window and
/// its calculated tracks restarted; the orientation is known again. Allocates nothing.
void anchor_particles(KfPfState& st, const HolderWatch& holder, const StationModel& station,
                      const KfPfParams& params);

/// The EKF's attitude set to the holder pose, its attitude covariance to the seat's
/// (phi_sigma about the tool z-axis, tilt_sigma about x and y), uncorrelated with the rest.
void anchor_ekf(EkfState& st, const HolderWatch& holder);

} // namespace fastrack::fusion
