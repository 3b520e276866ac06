// The KF-PF's converged mode (issue 10): an error-state Kalman filter around the
// particle cloud's mean. The cloud acquires the orientation globally (unknown
// start, bolt hypotheses); once it has, a cloud of 20 particles resolves the
// heading only to its own spread, while an error-state filter, linearised about
// one estimate, resolves it to what the accelerometer and the balancer carry
// (Solà, "Quaternion kinematics for the error-state Kalman filter", 2017, §7,
// global error: q_true = exp(δθ) ⊗ q). Error state [δp δv δθ δb_g δb_a]:
//   δṗ = δv,  δv̇ = −[C f]× δθ − C δb_a,  δθ̇ = −C δb_g,  δḃ = w.
// The covariance is propagated in closed sparse form over a short period (not
// per sample): per sample the nominal state only, so the tracker stays at about
// a microsecond per sample.
#pragma once

#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fastrack::fusion {

struct RefinerParams {
  bool enabled = true;                   ///< false: the KF-PF reports the cloud's mean (thesis)
  double gyro_noise = 2e-4;              ///< rate noise density, rad/s/√Hz (as EkfParams)
  double accel_noise = 0.05;             ///< specific-force noise density, m/s²/√Hz
  double gyro_bias_walk = 2e-5;          ///< rad/s²/√Hz
  double accel_bias_walk = 2e-3;         ///< m/s³/√Hz
  double position_noise_m = 0.002;       ///< 1σ of a balancer position
  double initial_gyro_bias_sigma = 2e-3; ///< rad/s, after the rest
  double initial_accel_bias_sigma = 0.1; ///< m/s²
  double initial_velocity_sigma = 0.05;  ///< m/s, at a seed in motion
  /// At rest (Rule 6-4): the velocity is measured as zero with this 1σ (m/s) and the
  /// gyro's reading as its bias with the rate noise over one sample.
  double rest_velocity_sigma = 0.005;
  double rest_rate_sigma = 0.01; ///< rad/s, 1σ of one rate sample at rest
  /// The measurements' own consistency: half the variance of the sample-to-sample
  /// change of the specific force and of the rate, averaged over this time constant
  /// (s), is what one sample carries beyond the model: white noise whatever makes it
  /// (a vibrating phone, the motor, a knock), and for the rate also the turn's own
  /// change, which the integrated attitude follows only as well as the gyro's scale
  /// and timing allow. The process noise per sample is the larger of the density's
  /// and that (no threshold).
  double vibration_time_s = 0.5;
  /// A motor tone aliased to a few hertz changes little from one sample to the next, so
  /// the consistency above misses it, yet it is no motion the balancer shows (a 4.5 Hz
  /// alias of 10 m/s² integrates to 12 mm). With this > 0 (s), the force's variance about
  /// its low-pass of this time constant counts too: what moves faster than the hand's
  /// motion is taken as noise, whatever its spectrum. 0: off (the default; measured in
  /// issue 11's report: tilted faces' worst tip 16.4 → 9.8 mm at 0.1 s, BROAD 26 0.83° → 0.92°).
  double slow_force_tau_s = 0.0;
  /// The balancer's innovations against the covariance the filter predicts for them:
  /// their normalised square per axis, averaged over this time constant (s). Where they
  /// are larger than predicted (a ratio above 1), the model is not what the samples
  /// show, and the attitude's part of the position update uses the observed innovation
  /// covariance, that ratio times the predicted one (innovation-based adaptive estimation,
  /// Mehra, IEEE TAC 15(2), 1970; Mohamed & Schwarz, J. Geodesy 73, 1999), while position
  /// and velocity follow the balancer as before. The case it is for: a motor's tones
  /// aliased to a few hertz, integrated as a 10 mm motion the balancer does not show; the
  /// cross-covariance built from that force turned the heading 5° in a 1.5 s free-run
  /// (tilted faces, electric seed 180). 0: off.
  double innovation_time_s = 0.1;
  /// The covariance is propagated once per this (s): the error dynamics change over
  /// seconds, and per sample it would double the tracker's cost.
  double covariance_period_s = 0.02;
  /// Mahalanobis distance between the filter and the cloud (both covariances and
  /// the floor below) beyond which the cloud has seen something the filter missed:
  /// the filter is seeded again from the cloud (fallback to the particles).
  double fallback_sigmas = 4.0;
  double fallback_floor_rad = 0.02; ///< added 1σ per axis in that test (the cloud's grain)
  /// The cloud's tilt is a measurement of the refiner's at every window end, with the
  /// cloud's spread plus this 1σ (rad); its heading is not (0: off). The windows'
  /// likelihood compares tracks over half a second and does not take a fast
  /// motion's accelerometer errors as tilt; the heading, which 20 particles resolve
  /// only to their grain, is the refiner's own (BROAD fast translation: inclination
  /// 0.95° → 0.70°).
  double cloud_tilt_sigma = 0.005;
};

/// Everything the refiner changes (part of KfPfState).
struct RefinerState {
  bool engaged = false; ///< seeded: its orientation is the tracker's output
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p{0, 0, 0};
  Eigen::Vector3d v{0, 0, 0};
  Eigen::Vector3d gyro_bias{0, 0, 0};
  Eigen::Vector3d accel_bias{0, 0, 0};
  Eigen::Matrix<double, 15, 15> cov = Eigen::Matrix<double, 15, 15>::Zero();
  // The covariance period's accumulators.
  double pending_dt = 0.0;
  Eigen::Vector3d pending_force{0, 0, 0};              ///< Σ C f dt, fixed frame
  Eigen::Matrix3d pending_c = Eigen::Matrix3d::Zero(); ///< Σ C dt
  double pending_qv = 0.0;                             ///< Σ velocity process noise, m²/s²
  double pending_qa = 0.0;                             ///< Σ attitude process noise, rad²
  Eigen::Vector3d pending_rate{0, 0, 0};               ///< Σ rate at rest (the bias measurement)
  int pending_rest = 0;                                ///< rest samples in the period
  bool pending_all_rest = true;                        ///< every sample of the period at rest
  // Specific-force consistency.
  Eigen::Vector3d previous_force{0, 0, 0};  ///< the last sample's
  Eigen::Vector3d previous_force2{0, 0, 0}; ///< the one before
  Eigen::Vector3d previous_rate{0, 0, 0};
  Eigen::Vector3d previous_rate2{0, 0, 0};
  int previous_samples = 0;            ///< how many of those are set (0..2)
  double force_variance = 0.0;         ///< m²/s⁴ per axis, of one sample's noise
  Eigen::Vector3d slow_force{0, 0, 0}; ///< the force's low-pass (slow_force_tau_s)
  double slow_variance = 0.0;          ///< m²/s⁴ per axis, of the force about it
  double rate_variance = 0.0;          ///< rad²/s² per axis
  double innovation_ratio = 1.0;       ///< observed / predicted innovation size (innovation_time_s)
  double since_position_s = 0.0;       ///< time since the last balancer position, s
  int seeds = 0;                       ///< times seeded (diagnostics, tests)
  int fallbacks = 0;                   ///< times seeded again because the cloud disagreed
};

/// One error-state refiner. Stateless apart from RefinerState, so the KF-PF's
/// set_state() restores it.
class ErrorStateRefiner {
public:
  explicit ErrorStateRefiner(const RefinerParams& params = {})
      : params_(params) {}
  const RefinerParams& params() const { return params_; }

  /// Seeds (or re-seeds) at an orientation with its 1σ covariance (fixed frame),
  /// position and velocity; keeps the bias estimates when `keep_biases`.
  void seed(RefinerState& s, const Eigen::Quaterniond& q, const Eigen::Matrix3d& attitude_cov,
            const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& gyro_bias,
            bool keep_biases) const;
  /// The gyro bias's 1σ at least `sigma` per axis (rad/s): a start that found no
  /// rest knows the bias only as well as the motion showed it.
  void widen_gyro_bias(RefinerState& s, const Eigen::Vector3d& sigma) const;
  /// One IMU sample: `raw_rate` the gyro's reading (the refiner's bias is its own),
  /// `force` the tracked point's specific force (tool frame). `at_rest`: the tool
  /// is still (Rule 6-4) or held on a bolt: no turn, zero velocity, the rate is bias.
  /// `trust_force` false (a knock, a rundown): the force is not the tool's motion.
  void predict(RefinerState& s, const Eigen::Vector3d& raw_rate, const Eigen::Vector3d& force,
               double gravity, double dt, bool at_rest, bool trust_force) const;
  /// One balancer position of the tracked point.
  void update_position(RefinerState& s, const Eigen::Vector3d& z) const;
  /// A measurement of the orientation (the cloud's mean) with its covariance (fixed frame).
  void update_attitude(RefinerState& s, const Eigen::Quaterniond& z,
                       const Eigen::Matrix3d& r) const;
  /// Squared Mahalanobis distance of `cloud` from the refiner's orientation, with
  /// the cloud's covariance and the floor added.
  double distance2(const RefinerState& s, const Eigen::Quaterniond& cloud,
                   const Eigen::Matrix3d& cloud_cov) const;
  /// The attitude error covariance (fixed frame), after flushing nothing.
  static Eigen::Matrix3d attitude_cov(const RefinerState& s) { return s.cov.block<3, 3>(6, 6); }

private:
  void propagate_covariance(RefinerState& s) const;
  void correct(RefinerState& s, const Eigen::Matrix<double, 15, 1>& dx) const;
  RefinerParams params_;
};

} // namespace fastrack::fusion
