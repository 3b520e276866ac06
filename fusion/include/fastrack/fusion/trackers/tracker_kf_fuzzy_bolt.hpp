// Fastened-bolt identification of the KF + fuzzy system (thesis §5.3.3,
// Rules 5-8..5-11): the position-sensor gate PSE_n ≤ MPSE + MMU (5-16, 5-17);
// one candidate ⇒ that bolt (5-8); several ⇒ Bolt_Output_1 =
// min(μ_PE(PE_n), μ_runtime) (5-18), the highest wins (5-9); a tie with one
// unfastened bolt among the tied ⇒ that one (5-10); otherwise Bolt_Output_2 =
// μ_PE·μ_PSE picks a provisional bolt (5-11), confirmed or revised at the next
// identified fastening by path consistency: the tip's travel since then
// against B_now − B_candidate.
//
// Figures 5-8 and 5-10 (the membership functions) are not in the thesis text;
// the defaults are choices (see each field).
#pragma once

#include <fastrack/fusion/fuzzy.hpp>
#include <fastrack/fusion/station_model.hpp>
#include <fastrack/fusion/tracker.hpp>

#include <vector>

namespace fastrack::fusion {

struct KfFuzzyBoltParams {
  double mmu = 0.003; ///< MMU: workpiece manufacturing uncertainty, m (choice)
  /// μ_PE: 1 up to this tip error, m, falling to 0 at pe_zero (choice).
  double pe_full = 0.01;
  double pe_zero = 0.06;
  /// μ_runtime: 1 up to this run time, s, falling to 0 at runtime_zero (choice: a calibrated
  /// 3DM-GX2 drifts < 3°/min, §4.4.3, so the tip estimate is good for tens of seconds).
  double runtime_full = 30.0;
  double runtime_zero = 300.0;
  double tie = 1e-6; ///< Bolt_Output_1 values this close are a tie
};

enum class BoltRule { None, Gate, Output1, LastUnfastened, Output2 };

struct BoltDecision {
  BoltIndex bolt = kNoBolt;
  BoltRule rule = BoltRule::None;
  bool provisional = false;
  double confidence = 0.0;
  std::vector<BoltIndex> candidates; ///< passed the gate
  std::vector<BoltIndex> tied;       ///< Rule 5-11: the bolts still possible
};

class KfFuzzyBoltIdentifier {
public:
  KfFuzzyBoltIdentifier(const StationModel& station, const KfFuzzyBoltParams& params);

  /// P the tracked point, T the estimated tip, runtime since the last full correction
  /// (excluding stationary time), fastened[n] for the bolts already done.
  BoltDecision identify(const Eigen::Vector3d& tracked_point, const Eigen::Vector3d& tip,
                        double runtime_s, const std::vector<bool>& fastened);
  /// Path consistency: which of `tied` was the previous bolt, given that the tip moved by
  /// `tip_travel` from it to the bolt `now`.
  BoltIndex resolve_previous(const std::vector<BoltIndex>& tied, BoltIndex now,
                             const Eigen::Vector3d& tip_travel) const;

  double mu_pe(double pe) const { return pe_(pe); }
  double mu_runtime(double runtime_s) const { return runtime_(runtime_s); }
  double mu_pse(double pse) const { return pse_(pse); }
  double gate_limit() const { return gate_; }

private:
  const StationModel* station_;
  KfFuzzyBoltParams params_;
  double gate_;
  Membership pe_;
  Membership runtime_;
  Membership pse_;
};

} // namespace fastrack::fusion
