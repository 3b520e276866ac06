// The balancer's slowly varying position error, estimated (choice beyond the
// thesis). The string encoders' error is not noise: it wanders over tens of
// seconds within ±max_error (thesis §6.4.1 models it as sinusoids of 0.1, 0.15
// and 0.3 rad/s, Fig. 6-15; §5.3.3 bounds it by 7 mm). Left alone it is most of
// the tip error at a bolt. The model is an offset and its rate, per axis a
// damped oscillator driven by noise (ė = r, ṙ = −ω²e − 2ζωr + noise): a bounded,
// zero-mean error that wanders at about ω, whose stationary spread is σₑ (from
// max_error) for the offset and ωσₑ for the rate (for a sinusoid exactly so).
// Unseen for a while it swings back through zero as the thesis' sinusoids do,
// where a first-order model (offset and rate each relaxing, τ 30 s and 3 s) held
// it near its last value: on the tilted faces the point was 5–7.6 mm off at S1
// after a free-run, and the tip 9.8 mm. Three things observe it:
//   - at rest the tool does not move: the reading is the rest point (a state
//     while the rest lasts) plus the error, so the rest shows the error's rate;
//   - seated in its holder the rest point is the seat's, known: the error itself;
//   - at an identified bolt the tip is known, which measures the error and the
//     orientation together (the part across the lever is shared between them).
// While the tool moves nothing observes it: the oscillator runs on from what the
// last rest or bolt showed, and the covariance grows back to the prior.
#pragma once

#include <Eigen/Core>

#include <optional>

namespace fastrack::fusion {

struct BalancerDriftParams {
  bool enabled = true;
  /// ω of the oscillator, rad/s (choice: the middle of the thesis' sinusoids, 0.1,
  /// 0.15 and 0.3 rad/s). With σₑ from max_error it sets the rate's spread, ωσₑ
  /// (7 mm: 0.8 mm/s). Tilted faces, worst tip at rundown start with tool.log
  /// (median): 10.7 mm (1.73) at ½×, 7.6 (1.52) at 1×, 11.2 (2.90) at 2×; the
  /// first-order model had 9.8 (2.47).
  double frequency_rad_s = 0.2;
  /// ζ of that oscillator (choice: 0.5, a spectrum as broad as the thesis' three
  /// frequencies about ω). Tilted faces, worst tip with tool.log (median): 8.8 mm
  /// (1.41) at 0.25, 7.6 (1.52) at 0.5, 8.2 (1.82) at 0.95.
  double damping_ratio = 0.5;
  double reading_sigma_m = 0.0003; ///< 1σ of one reading at rest, per axis
  /// A reading that has moved more than this (any axis, m) from the reading of the
  /// rest's older snapshot, beyond what max_rate_ms allows over that time, ends the
  /// rest: the tool is moving (choice; the innovation is no test, as a slow lift is
  /// followed as drift).
  double rest_gate_m = 0.001;
  double max_rate_ms = 0.0015; ///< fastest drift (the thesis' sinusoids: 1.2 mm/s)
  /// The motion that ends a rest is seen late (a slow lift stays under the IMU's
  /// stillness limits for a while), so the rest's last this-to-twice-this s are
  /// dropped when it ends: the estimate goes back to a snapshot that old.
  double rest_rollback_s = 0.25;
  double holder_sigma_m = 0.001; ///< repeatability of the holder's seat, 1σ per axis
  double bolt_sigma_m = 0.002;   ///< the bolt's place, 1σ per axis (the thesis' MMU)
  /// A bolt whose residual is beyond this many σ of the joint prediction does not
  /// update the estimate (the thesis' full orientation correction is used instead).
  double gate_sigmas = 3.0;
};

/// What a bolt contact told the estimate.
struct BoltFixResult {
  Eigen::Vector3d rotation; ///< δθ, fixed frame: q ← exp(δθ) ⊗ q
};

class BalancerDrift {
public:
  /// Prior: zero error, σ per axis; offset() never exceeds bound in norm.
  void reset(const BalancerDriftParams& params, double sigma_m, double bound_m);

  /// Time passes: the oscillator runs on; the covariance grows towards the prior.
  void predict(double dt);
  /// A reading at rest (the first one of a rest starts it). False when the
  /// reading has moved beyond the rest gate: the caller ends the rest. The rest ends with
  /// end_rest(), which rolls the estimate back by rest_rollback_s.
  bool measure_at_rest(const Eigen::Vector3d& reading);
  void end_rest();
  bool resting() const { return resting_; }
  /// The current rest is in the holder: its point is `point` (once per seating).
  void seat(const Eigen::Vector3d& point);
  /// The tip was at the bolt: residual = bolt − estimated tip (tip from the
  /// corrected point), lever = the tip from the tracked point in the fixed frame,
  /// orientation_cov = the orientation's covariance in the fixed frame (rad²).
  /// Joint update of error and orientation; nothing when the residual is gated out.
  std::optional<BoltFixResult> fix_at_bolt(const Eigen::Vector3d& residual,
                                           const Eigen::Vector3d& lever,
                                           const Eigen::Matrix3d& orientation_cov);

  /// Enabled, and the station names an error to estimate (max_error > 0).
  bool active() const { return params_.enabled && offset_var_ > 0.0; }
  /// The error estimate, within the station's bound (the filter's own state is not).
  Eigen::Vector3d offset() const;
  Eigen::Vector3d rate() const { return x_.segment<3>(3); }
  Eigen::Matrix3d offset_covariance() const { return p_.topLeftCorner<3, 3>(); }

private:
  using State = Eigen::Matrix<double, 9, 1>; ///< offset, rate, rest point
  using Covariance = Eigen::Matrix<double, 9, 9>;
  void update(const Eigen::Matrix<double, 3, 9>& h, const Eigen::Vector3d& innovation,
              const Eigen::Matrix3d& noise);
  BalancerDriftParams params_;
  double offset_var_ = 0.0;
  double bound_m_ = 0.0;
  bool resting_ = false;
  State x_ = State::Zero();
  Covariance p_ = Covariance::Zero();
  // Snapshots during a rest, for the roll-back at its end.
  struct Snapshot {
    State x = State::Zero();
    Covariance p = Covariance::Zero();
    double age_s = 0.0;
    Eigen::Vector3d reading = Eigen::Vector3d::Zero();
  };
  Eigen::Vector3d last_reading_ = Eigen::Vector3d::Zero();
  Snapshot older_;
  Snapshot newer_;
};

} // namespace fastrack::fusion
