// Bolt identification for the KF-PF (bolt_identification.hpp).
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/kfpf/bolt_identification.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_drift.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace fastrack::fusion {

namespace {

Eigen::Vector3d particle_tip(const ParticleArrays& ps, std::size_t i, const Eigen::Vector3d& l) {
  return Eigen::Vector3d(ps.p[0][i], ps.p[1][i], ps.p[2][i]) + ps.orientation(i) * l;
}

/// §4: the particle moves towards the orientation the bolt implies by the gain
/// (1: takes it, the thesis), then is re-spread (restart_at_bolt).
void correct_at_bolt(KfPfState& st, std::size_t i, const StationModel& station,
                     const KfPfParams& params, BoltIndex bolt, double gain) {
  const BoltModel& b = station.bolts[static_cast<std::size_t>(bolt)];
  const Eigen::Quaterniond qi = st.particles.orientation(i);
  const Eigen::Quaterniond q_bolt =
      orientation_at_bolt(corrected_reading(st), b.position, b.axis, station.tip_offset, qi);
  restart_at_bolt(st, i, gain >= 1.0 ? q_bolt : qi.slerp(gain, q_bolt), params);
}

/// The gain of the bolt's orientation against the particles' (kfpf_params.hpp,
/// orientation_sigma_floor): a scalar Kalman gain on the rotation, with a gate
/// that falls back to the thesis' full correction when the two disagree.
double bolt_correction_gain(const KfPfState& st, const StationModel& station,
                            const KfPfParams& params, BoltIndex bolt) {
  if (params.bolt_gain_override >= 0.0) {
    return std::min(params.bolt_gain_override, 1.0);
  }
  if (!st.orientation_known) {
    return 1.0;
  }
  const auto& ps = st.particles;
  const std::size_t n = ps.size();
  const Eigen::Quaterniond centre = ps.orientation(st.best);
  // Spread of the cloud about the best particle, and the mean's distance from the bolt's.
  double spread = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double angle = ps.orientation(i).angularDistance(centre);
    spread += ps.weight[i] * angle * angle;
  }
  const Eigen::Quaterniond mean = ps.mean_orientation(st.best);
  const BoltModel& b = station.bolts[static_cast<std::size_t>(bolt)];
  const Eigen::Quaterniond q_bolt =
      orientation_at_bolt(corrected_reading(st), b.position, b.axis, station.tip_offset, mean);
  const Eigen::Vector3d arm = b.position - corrected_reading(st) - station.tip_offset.z() * b.axis;
  const double lever = std::max(arm.norm(), 1e-3);
  const double sigma_bolt = station.position_max_error / std::sqrt(3.0) / lever;
  const double var_pf =
      std::max(spread, params.orientation_sigma_floor * params.orientation_sigma_floor);
  const double var_bolt = sigma_bolt * sigma_bolt;
  const double gap = mean.angularDistance(q_bolt);
  if (gap > params.bolt_gate_sigmas * std::sqrt(var_pf + var_bolt)) {
    return 1.0;
  }
  return var_pf / (var_pf + var_bolt);
}

/// (6-21) The PEP limit. It is written for a cloud that has chosen its orientation. While
/// the cloud still spreads the heading over the turn (an unknown start's first window, a
/// reacquisition), the particles are a heading step 2π/n apart, and the tip of the one
/// nearest the truth can be half a step's arc from the bolt the tool is at, whatever the
/// evidence: the limit widens by that arc, so the right bolt does not lose its nearest
/// particles to a neighbour's (twelve-bolt pneumatic seed 52: B1's nearest two at 38 and
/// 39 mm with the limit at 35, B3's at 21 and 25; all agreed on B3).
double pep_limit(const KfPfState& st, const StationModel& station, const KfPfParams& params) {
  if (st.orientation_known) {
    return params.pep_limit_m;
  }
  const auto& ps = st.particles;
  // The arc is about the vertical: the tip offset's horizontal reach, the widest particle's.
  double reach = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    reach = std::max(reach, (ps.orientation(i) * station.tip_offset).head<2>().norm());
  }
  const double step =
      2.0 * std::numbers::pi / static_cast<double>(std::max<std::size_t>(ps.size(), 1));
  return params.pep_limit_m + 0.5 * step * reach;
}

struct ParticleChoice {
  BoltIndex bolt = kNoBolt;
  double pep = 0.0;
};

} // namespace

void restart_at_bolt(KfPfState& st, std::size_t i, const Eigen::Quaterniond& q,
                     const KfPfParams& params) {
  auto& ps = st.particles;
  const double sigma =
      params.respread_fraction * params.orientation_noise * std::sqrt(params.window_s);
  const Eigen::Vector3d r(st.random.normal(), st.random.normal(), st.random.normal());
  ps.set_orientation(i, (q * rotation_vector_to_quaternion(sigma * r)).normalized());
  for (std::size_t c = 0; c < 3; ++c) {
    ps.pc[c][i] = ps.p[c][i];
    ps.vc[c][i] = ps.v[c][i];
  }
  ps.ape[i] = 0.0;
}

void identify_fastened_bolt(KfPfState& st, const StationModel& station, const KfPfParams& params,
                            TimeNs t, std::vector<BoltEvent>& events, BoltIndex prior) {
  const int index = st.fastenings++;
  const auto corrected = [&] {
    // A bolt has fixed the orientation: the start-up noise schedule and the long
    // first window are over, and a fresh window begins.
    st.orientation_known = true;
    st.heading_anchored = true;
    st.reacquiring = false;
    st.moving_time_s = std::max(st.moving_time_s, params.unknown_noise_settle_s);
    st.window_elapsed_s = 0.0;
    st.window_length_s = params.window_s;
  };
  gate_candidates(st.last_position, station,
                  station.position_max_error + params.manufacturing_uncertainty_m, st.candidates);
  if (prior != kNoBolt &&
      std::find(st.candidates.begin(), st.candidates.end(), prior) != st.candidates.end()) {
    st.candidates.assign(1, prior);
  }
  BoltEvent event;
  event.t = t;
  event.fastening_index = index;
  event.candidates = st.candidates;
  if (st.candidates.empty()) {
    // A rundown away from every bolt: reported, nothing to correct.
    events.push_back(std::move(event));
    return;
  }
  auto& ps = st.particles;
  const std::size_t n = ps.size();
  // (6-18) each particle's tip error to every candidate; its bolt is the nearest.
  std::vector<ParticleChoice> choice(n);
  // Each particle's tip from the balancer's corrected reading and the particle's
  // orientation: the tool is held still on the bolt, and what the particles' own
  // positions integrated of the rundown's vibration before its onset was confirmed
  // (evidence and confirmation, ~0.2 s of up to 15 m/s² RMS) is no motion.
  const Eigen::Vector3d point = corrected_reading(st);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d tip = point + ps.orientation(i) * station.tip_offset;
    double best = std::numeric_limits<double>::infinity();
    for (BoltIndex c : st.candidates) {
      const double d = (tip - station.bolts[static_cast<std::size_t>(c)].position).norm();
      if (d < best) {
        best = d;
        choice[i] = {c, d};
      }
    }
  }
  // (6-21, 6-22) particles beyond the PEP limit are on a wrong path: they are
  // replaced by particles within it (all kept if none is within).
  std::vector<std::size_t> valid;
  const double limit = pep_limit(st, station, params);
  for (std::size_t i = 0; i < n; ++i) {
    if (choice[i].pep <= limit) {
      valid.push_back(i);
    }
  }
  if (valid.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      valid.push_back(i);
    }
  }
  const bool ambiguous_before = st.hypotheses.size() > 1;
  if (!ambiguous_before) {
    // TAPE starts when the sequence first becomes ambiguous.
    std::fill(ps.tape.begin(), ps.tape.end(), 0.0);
  }
  for (std::size_t i = 0; i < n; ++i) {
    ps.tape[i] += params.tape_pep_weight * choice[i].pep; // (6-20)
  }
  const BoltIndex first_choice = choice[valid.front()].bolt;
  const bool all_agree = std::all_of(valid.begin(), valid.end(),
                                     [&](std::size_t i) { return choice[i].bolt == first_choice; });
  event.confidence = static_cast<double>(valid.size()) / static_cast<double>(n);

  if (all_agree) {
    if (ambiguous_before) {
      // Deferred resolution: the minimum-TAPE particle's sequence is the one.
      std::size_t winner = valid.front();
      for (std::size_t i : valid) {
        if (ps.tape[i] < ps.tape[winner]) {
          winner = i;
        }
      }
      const auto& resolved = st.hypotheses[static_cast<std::size_t>(ps.hypothesis[winner])].bolts;
      const int first_index = index - static_cast<int>(resolved.size());
      for (std::size_t k = 0; k < resolved.size(); ++k) {
        st.identified.push_back(resolved[k]);
        if (k < st.provisional.size() && st.provisional[k] != resolved[k]) {
          BoltEvent revision;
          revision.t = t;
          revision.fastening_index = first_index + static_cast<int>(k);
          revision.bolt = resolved[k];
          revision.revision = true;
          revision.confidence = event.confidence;
          events.push_back(std::move(revision));
        }
      }
      st.provisional.clear();
    }
    st.identified.push_back(first_choice);
    event.bolt = first_choice;
    // One pool again; every particle collapses onto the bolt's orientation.
    st.hypotheses.assign(1, SequenceHypothesis{});
    // With the balancer error estimated, the bolt updates error and orientation
    // together (kfpf_drift.hpp), unless it disagrees beyond the gate.
    // Only once a known start, the holder or a bolt has anchored the heading: the
    // first bolt after an unknown start corrects fully, as the thesis does.
    const bool drift_update = !ambiguous_before && st.balancer_drift.active() &&
                              st.orientation_known && st.heading_anchored &&
                              params.bolt_gain_override < 0.0;
    const bool jointly = drift_update && correct_drift_at_bolt(st, station, params, first_choice);
    // Right after a multi-hypothesis resolution the pools were each corrected to
    // their own bolt: the full correction, as the thesis does.
    double gain = 1.0;
    if (!ambiguous_before && !drift_update) {
      gain = bolt_correction_gain(st, station, params, first_choice);
    }
    for (std::size_t i = 0; i < n; ++i) {
      ps.hypothesis[i] = 0;
      ps.tape[i] = 0.0;
      if (!jointly) {
        correct_at_bolt(st, i, station, params, first_choice, gain);
      }
    }
    corrected();
    events.push_back(std::move(event));
    return;
  }

  // Multi-hypothesis: one pool per (previous hypothesis, bolt) pair, the
  // particles split evenly, each pool corrected to its own bolt.
  std::vector<std::pair<int, BoltIndex>> keys;
  for (std::size_t i : valid) {
    const std::pair<int, BoltIndex> key{ps.hypothesis[i], choice[i].bolt};
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      keys.push_back(key);
    }
  }
  std::sort(keys.begin(), keys.end());
  std::vector<SequenceHypothesis> next_hypotheses;
  for (const auto& [h, bolt] : keys) {
    SequenceHypothesis hyp = st.hypotheses[static_cast<std::size_t>(h)];
    hyp.bolts.push_back(bolt);
    hyp.current = bolt;
    next_hypotheses.push_back(std::move(hyp));
  }
  auto& out = st.scratch;
  const std::size_t pools = keys.size();
  std::size_t slot = 0;
  double best_mean_tape = std::numeric_limits<double>::infinity();
  BoltIndex provisional = kNoBolt;
  for (std::size_t k = 0; k < pools; ++k) {
    std::vector<std::size_t> members;
    double tape_sum = 0.0;
    for (std::size_t i : valid) {
      if (ps.hypothesis[i] == keys[k].first && choice[i].bolt == keys[k].second) {
        members.push_back(i);
        tape_sum += ps.tape[i];
      }
    }
    const double mean_tape = tape_sum / static_cast<double>(members.size());
    if (mean_tape < best_mean_tape) {
      best_mean_tape = mean_tape;
      provisional = keys[k].second;
    }
    const std::size_t share = n / pools + (k < n % pools ? 1 : 0);
    for (std::size_t j = 0; j < share; ++j) {
      // Evenly over the members: a systematic draw with equal weights.
      const std::size_t from = members[j * members.size() / share];
      out.copy_from(ps, from, slot);
      out.hypothesis[slot] = static_cast<int>(k);
      ++slot;
    }
  }
  std::swap(st.particles, st.scratch);
  st.hypotheses = std::move(next_hypotheses);
  for (std::size_t i = 0; i < n; ++i) {
    correct_at_bolt(st, i, station, params,
                    st.hypotheses[static_cast<std::size_t>(st.particles.hypothesis[i])].current,
                    1.0);
  }
  corrected();
  st.best = 0;
  st.provisional.push_back(provisional);
  event.bolt = provisional;
  event.provisional = true;
  event.candidates.clear();
  for (const auto& key : keys) {
    if (std::find(event.candidates.begin(), event.candidates.end(), key.second) ==
        event.candidates.end()) {
      event.candidates.push_back(key.second);
    }
  }
  events.push_back(std::move(event));
}

void describe_hypotheses(const KfPfState& st, const StationModel& station, TrackState& out) {
  if (station.bolts.empty()) {
    out.hypotheses.clear();
    return;
  }
  const auto& ps = st.particles;
  const std::size_t n = ps.size();
  std::size_t pools = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i == 0 || ps.hypothesis[i] != ps.hypothesis[i - 1]) {
      ++pools;
    }
  }
  out.hypotheses.resize(pools);
  std::size_t begin = 0;
  for (std::size_t k = 0; k < pools; ++k) {
    std::size_t end = begin + 1;
    while (end < n && ps.hypothesis[end] == ps.hypothesis[begin]) {
      ++end;
    }
    const std::size_t rep = (st.best >= begin && st.best < end) ? st.best : begin;
    const Eigen::Vector3d tip = particle_tip(ps, rep, station.tip_offset);
    BoltHypothesis& h = out.hypotheses[k];
    h.tip_bolt = kNoBolt;
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b < station.bolts.size(); ++b) {
      const double d = (tip - station.bolts[b].position).norm();
      if (d <= station.bolts[b].radius && d < nearest) {
        nearest = d;
        h.tip_bolt = static_cast<BoltIndex>(b);
      }
    }
    h.weight = static_cast<double>(end - begin) / static_cast<double>(n);
    h.sequence.assign(st.identified.begin(), st.identified.end());
    const auto hi = static_cast<std::size_t>(ps.hypothesis[begin]);
    if (hi < st.hypotheses.size()) {
      const auto& pending = st.hypotheses[hi].bolts;
      h.sequence.insert(h.sequence.end(), pending.begin(), pending.end());
    }
    begin = end;
  }
}

} // namespace fastrack::fusion
