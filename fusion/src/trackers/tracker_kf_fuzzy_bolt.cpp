// Rules 5-8..5-11: fastened bolt identification with the position-sensor gate and fuzzy outputs.
#include <fastrack/fusion/pse_gate.hpp>
#include <fastrack/fusion/trackers/tracker_kf_fuzzy_bolt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace fastrack::fusion {

KfFuzzyBoltIdentifier::KfFuzzyBoltIdentifier(const StationModel& station,
                                             const KfFuzzyBoltParams& params)
    : station_(&station)
    , params_(params)
    , gate_(station.position_max_error + params.mmu)
    , pe_(Membership::left_shoulder(params.pe_full, params.pe_zero))
    , runtime_(Membership::left_shoulder(params.runtime_full, params.runtime_zero))
    // μ_PSE (Fig. 5-10 b): 1 at a perfect fit, 0 at the gate's edge (choice).
    , pse_(Membership::left_shoulder(0.0, gate_)) {}

BoltDecision KfFuzzyBoltIdentifier::identify(const Eigen::Vector3d& p, const Eigen::Vector3d& tip,
                                             double runtime_s, const std::vector<bool>& fastened) {
  BoltDecision d;
  gate_candidates(p, *station_, gate_, d.candidates); // (5-16), (5-17)
  if (d.candidates.empty()) {
    return d;
  }
  if (d.candidates.size() == 1) { // Rule 5-8
    d.bolt = d.candidates.front();
    d.rule = BoltRule::Gate;
    d.confidence = 1.0;
    return d;
  }
  // Rule 5-9: Bolt_Output_1 = min(μ_PE, μ_runtime) (min implication, [118], [119]).
  const double mu_rt = runtime_(runtime_s);
  double best = -1.0;
  for (BoltIndex n : d.candidates) {
    const double pe =
        (tip - station_->bolts[static_cast<std::size_t>(n)].position).norm(); // (5-18)
    best = std::max(best, std::min(pe_(pe), mu_rt));
  }
  for (BoltIndex n : d.candidates) {
    const double pe = (tip - station_->bolts[static_cast<std::size_t>(n)].position).norm();
    if (std::min(pe_(pe), mu_rt) >= best - params_.tie) {
      d.tied.push_back(n);
    }
  }
  if (d.tied.size() == 1 && best > 0.0) {
    d.bolt = d.tied.front();
    d.rule = BoltRule::Output1;
    d.confidence = best;
    d.tied.clear();
    return d;
  }
  // Rule 5-10: one unfastened bolt among the tied.
  BoltIndex unfastened = kNoBolt;
  int open = 0;
  for (BoltIndex n : d.tied) {
    if (static_cast<std::size_t>(n) >= fastened.size() || !fastened[static_cast<std::size_t>(n)]) {
      unfastened = n;
      ++open;
    }
  }
  if (open == 1) {
    d.bolt = unfastened;
    d.rule = BoltRule::LastUnfastened;
    d.confidence = std::max(best, 0.5);
    d.tied.clear();
    return d;
  }
  // Rule 5-11: Bolt_Output_2 = μ_PE·μ_PSE (product), provisional.
  double best2 = -1.0;
  for (BoltIndex n : d.tied) {
    const auto& b = station_->bolts[static_cast<std::size_t>(n)];
    const double pe = (tip - b.position).norm();
    const double pse = position_sensor_error(p, b.position, station_->tip_offset);
    const double out2 = pe_(pe) * pse_(pse);
    if (out2 > best2) {
      best2 = out2;
      d.bolt = n;
    }
  }
  d.rule = BoltRule::Output2;
  d.provisional = true;
  d.confidence = std::max(0.0, best2) / static_cast<double>(d.tied.size());
  return d;
}

BoltIndex KfFuzzyBoltIdentifier::resolve_previous(const std::vector<BoltIndex>& tied, BoltIndex now,
                                                  const Eigen::Vector3d& tip_travel) const {
  // The estimated travel is wrong by the orientation error, but the same for every
  // candidate: the one whose bolt-to-bolt vector matches it best is the previous bolt.
  BoltIndex best = kNoBolt;
  double best_err = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d b_now = station_->bolts[static_cast<std::size_t>(now)].position;
  for (BoltIndex c : tied) {
    const Eigen::Vector3d expected = b_now - station_->bolts[static_cast<std::size_t>(c)].position;
    const double err = (expected - tip_travel).norm();
    if (err < best_err) {
      best_err = err;
      best = c;
    }
  }
  return best;
}

} // namespace fastrack::fusion
