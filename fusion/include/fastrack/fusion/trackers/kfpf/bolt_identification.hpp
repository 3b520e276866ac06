// Bolt identification for the KF-PF (algorithms.md §3; thesis §5.3.3, §6.5.1):
// the position-sensor gate (5-16, 5-17), the per-particle tip error PEP (6-18),
// the multi-hypothesis sequence with TAPE (6-20) and the PEP limit (6-21, 6-22),
// and the orientation correction at the identified bolt (§4, 5-19).
#pragma once

#include <fastrack/fusion/pse_gate.hpp>
#include <fastrack/fusion/station_model.hpp>
#include <fastrack/fusion/tracker.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_params.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_state.hpp>

#include <vector>

namespace fastrack::fusion {

/// Particle i takes orientation q at a bolt, re-spread at a tenth of the noise the
/// process adds over one window (§4), and its window comparison starts afresh.
void restart_at_bolt(KfPfState& state, std::size_t i, const Eigen::Quaterniond& q,
                     const KfPfParams& params);

/// A fastening was detected at t: identify the bolt over the particles, update
/// the hypotheses, correct the orientation and append the events (one for this
/// fastening, plus revisions of earlier provisional ones when a multi-hypothesis
/// sequence resolves). `prior`: the bolt the tool controller was enabled for, if known;
/// where it passes the gate it is the only candidate (the tool ran there).
void identify_fastened_bolt(KfPfState& state, const StationModel& station, const KfPfParams& params,
                            TimeNs t, std::vector<BoltEvent>& events, BoltIndex prior = kNoBolt);

/// Fills out.hypotheses: one entry per particle pool (tip bolt, share, sequence).
void describe_hypotheses(const KfPfState& state, const StationModel& station, TrackState& out);

} // namespace fastrack::fusion
