// Every tunable of the KF-PF (algorithms.md §5, Option 3), with its unit and
// default. Defaults were chosen on the BROAD sessions (see tests/evaluate and
// the integrator report); thesis values are cited where they apply.
#pragma once

#include <fastrack/fusion/calibration/attitude_from_motion.hpp>
#include <fastrack/fusion/detectors/fastening_detector.hpp>
#include <fastrack/fusion/detectors/rundown_arbiter.hpp>
#include <fastrack/fusion/trackers/kfpf/balancer_drift.hpp>
#include <fastrack/fusion/trackers/kfpf/heading_consistency.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_position_filter.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_refiner.hpp>
#include <fastrack/fusion/trackers/kfpf/magnetic_heading.hpp>

namespace fastrack::fusion {

/// How a window's particles are weighed.
enum class KfPfLikelihood {
  Ape,        ///< the thesis: APE of the calculated vs the KF track (6-10), weights (6-15)
  Innovation, ///< the position KF's innovations: w ∝ exp(−Σ‖z − P⁻‖² / (2·S·T))
};

/// What the tracker reports as its orientation.
enum class KfPfOutput {
  BestParticle, ///< the particle with the highest weight at the last resampling
  WeightedMean, ///< the normalised weighted mean of the particle quaternions
};

struct KfPfParams {
  int particles = 20; ///< N (thesis: 5, 20, 80; 20 chosen)

  /// Process noise on ω as an angle random walk, rad/√s: each IMU step adds a
  /// zero-mean Gaussian rate of σ = noise/√Δt per axis (§5 choice). The thesis'
  /// "covariance 0.006" at 100 Hz is 0.077 rad/s per step, i.e. 0.0077 rad/√s.
  double orientation_noise = 0.004;
  /// The noise is drawn once per this period (the thesis' 100 Hz step), s.
  double noise_period_s = 0.01;
  /// Unknown initial orientation: the noise starts this many times higher...
  double unknown_noise_gain = 4.0;
  /// ...and decreases linearly to its final value over this much moving time, s
  /// (thesis, 20 particles: ×16 over 150 s; see kfpf_params_for).
  double unknown_noise_settle_s = 20.0;
  /// 1σ of the tight Gaussian around a known initial orientation, rad.
  double known_init_sigma = 0.005;

  double window_s = 0.5;               ///< ΔT_s, s of motion between resamplings (thesis: 1 s)
  double first_window_unknown_s = 3.0; ///< ΔT_1 when the orientation is unknown
  /// Floor on σ of (6-15), in APE's unit (m summed over the window's samples):
  /// σ = max((mean APE − min APE)/3, floor). 0 is the thesis' rule.
  double likelihood_sigma_floor_m = 0.0;
  KfPfLikelihood likelihood = KfPfLikelihood::Innovation;
  /// Innovation likelihood only: T, the tempering of the Gaussian (≥ 1 widens it
  /// to cover model errors the KF does not know, e.g. accelerometer scale).
  double innovation_temperature = 100.0;
  KfPfOutput output = KfPfOutput::WeightedMean;
  /// A pool is resampled at a window's end when its effective sample size falls
  /// below this fraction of its particles (Doucet & Johansen, "A tutorial on particle
  /// filtering and smoothing", 2009: N/2); 1: every window (the thesis).
  double resample_ess_fraction = 0.5;

  PositionFilterParams position; ///< the shared position KF

  double bias_time_s = 1.0; ///< Rules 6-1..6-3: gyro bias from the first rest second
  /// Keep averaging the bias (and the tilt) while the initial rest lasts beyond
  /// bias_time_s (Rule 4-1: "averages grow while stationary").
  bool bias_over_initial_rest = true;
  /// An unknown start that finds no rest (a restart while the tool moves: the rest's
  /// undisturbed samples cover less than half of bias_time_s) takes its tilt from the
  /// motion, the balancer's acceleration against the force (attitude_from_motion.hpp),
  /// and chooses the heading as after a rest. Its gravity is the station's.
  AttitudeFromMotionParams attitude_from_motion;

  // Stationary state with the position sensor (Rule 6-4).
  double still_gyro_max = 0.03;   ///< |ω_axis| limit, rad/s
  double still_accel_noise = 0.4; ///< |a − mean a| limit per axis, m/s² (about 5σ of the noise)
  double still_position_error = 0.002; ///< |p − mean p| limit per axis, m
  double still_time_s = 1.0;           ///< t_stationary
  /// Motion is evident in a sample when the IMU breaks the limits above or the
  /// balancer moved faster than this over translation_period_s (m/s). Only such
  /// samples count as the windows' time of motion: not the second after a knock
  /// that Rule 6-4 needs to call the tool still again (choice: a tap on a resting
  /// tool — BROAD's tapping trials — carries no track to compare).
  double translation_speed_ms = 0.01;
  double translation_period_s = 0.2;
  /// A specific force changing faster than this (any axis, m/s³) is a knock on the
  /// case, not the tool's motion (choice: a hand's motion stays under ~1000 m/s³,
  /// 20 m/s² at 10 Hz; a knock rings at tens of Hz with g's); it is held out for
  /// impulse_hold_s after the last such change.
  double impulse_jerk = 4000.0;
  double impulse_hold_s = 0.03;
  /// In the initial rest, IMU motion shorter than this with the balancer still is
  /// a knock, not the end of the rest: the bias average goes on without it.
  /// (choice: a 4 g knock breaks the limits for 15–30 ms as it rings down; two may
  /// come close together; the rest's end waits this long for a hand's motion).
  double tap_max_s = 0.06;
  /// The heading is seen only through translation (the balancer against the rotated
  /// force; thesis §6.4): after this much motion with no translation (rotation about
  /// the tracked point, s) the gyro alone has carried it, and the track is not valid
  /// (TrackState::heading_unobserved) until window_s of translation, the holder or a
  /// bolt has observed it again (choice: a residual gyro bias of 1 mrad/s after the
  /// rest walks the heading about 1° in 20 s).
  double heading_unobserved_s = 20.0;
  /// The measurements contradict the cloud when even its best particle's position
  /// innovations are this many times what its position filter expects: the window's
  /// smallest Σ‖z − P⁻‖², over S·(updates in the window), averaged over
  /// contradiction_time_s of motion (a consistent filter gives about 3, the three
  /// axes; a fast motion's unmodelled accelerometer errors about 3–18 per window on
  /// BROAD; a heading tens of degrees wrong, 50–500). The cloud is then re-spread in
  /// heading (360°/N apart about its tilt, (6-19)) and chooses again over an unknown
  /// start's first window; the track is not valid until it has. 0: never.
  double contradiction_nis = 40.0;
  double contradiction_time_s = 2.0;
  /// The horizontal acceleration the balancer sees against the tracked one
  /// (heading_consistency.hpp): a heading off by more than its max_error_rad, with
  /// coherent evidence, contradicts the cloud as above, whatever the samples' noise.
  HeadingConsistencyParams heading_check;
  /// The magnetometer's heading ([tracker] use_magnetometer; magnetic_heading.hpp).
  MagneticHeadingParams magnetometer;
  /// The heading measurements (the field's, the balancer's) update the refiner and
  /// pull the cloud's mean over this time constant, s.
  double heading_pull_time_s = 2.0;

  // Bolt identification (§3) and correction (§4).
  double manufacturing_uncertainty_m = 0.002; ///< MMU of (5-17)
  double pep_limit_m = 0.035;     ///< drop a particle farther than this from its bolt (6-21, 6-22)
  double tape_pep_weight = 20.0;  ///< weight of PEP in TAPE (6-20)
  double respread_fraction = 0.1; ///< re-spread after a correction at 1/10 of the process noise
  /// While a rundown is detected (Rules 5-4..5-7) the tool is held on the bolt:
  /// ω ← 0, no accelerometer update, no window time, as at rest (choice: the gyro
  /// and accelerometer see the motor's vibration, not the tool's motion).
  bool hold_on_bolt = true;
  /// The correction at a bolt (§4, 5-19) is a measurement, not a reset (choice,
  /// beyond the thesis): its x-column comes from the balancer position, so it
  /// carries the encoder error (up to MPSE / L'x ≈ 2.4° at 7 mm and 165 mm), and
  /// it is blended into each particle with the Kalman gain
  /// K = σ_pf² / (σ_pf² + σ_bolt²). σ_bolt = the per-axis encoder error
  /// (position_max_error / √3) over L'x; σ_pf = the particles' spread, at least
  /// this floor (rad), which stands for what a converged 20-particle cloud misses.
  double orientation_sigma_floor = 0.006;
  /// When the filter's orientation and the bolt's disagree by more than this many
  /// σ of the two together, the filter is taken as wrong and the bolt's orientation
  /// replaces it (K = 1, the thesis' full correction); also before the orientation
  /// is known and for every multi-hypothesis pool.
  double bolt_gate_sigmas = 3.0;
  /// ≥ 0: use this gain at every bolt instead (1 = the thesis' full correction).
  double bolt_gain_override = -1.0;
  /// The balancer's slow error (balancer_drift.hpp). When enabled, the bolt
  /// correction is its joint update with the orientation, whose prior is the
  /// particles' spread, at least orientation_sigma_floor in tilt and this in
  /// heading (rad): the heading is what the windows see least.
  BalancerDriftParams balancer_drift;
  double heading_sigma_floor = 0.015;
  AccelFasteningParams fastening; ///< Rules 5-4..5-7 (fusion-A's detector)
  /// Which rundowns identify a bolt: the tool controller's, else vibration while held
  /// still (rundown_arbiter.hpp); replaces Rules 5-4..5-7 in the KF-PF.
  RundownArbiterParams rundown;
  /// The converged mode: once the cloud knows the orientation, an error-state
  /// filter seeded from its mean gives the output (kfpf_refiner.hpp).
  RefinerParams refiner;

  /// Gyro saturation (thesis Table 6-4; choice beyond it): a rate component at
  /// this fraction of StationModel::gyro_range or more is clipped. The angle about
  /// the clipped axis then falls short by up to saturation_rate_margin·range·T_clip.
  /// When the rate is back in range the particles are spread over that bound about
  /// the axis (360°/N apart when it is a full turn). Up to saturation_valid_max_rad
  /// the track stays valid and the next window chooses; beyond it the track is not
  /// valid from then on, the noise schedule of an unknown start runs again, the first
  /// window is the unknown start's, and the track is valid again when a bolt
  /// re-anchors it or after unknown_noise_settle_s of motion, not after one window.
  double saturation_fraction = 0.99;
  /// ...and the reading stays put (|Δ| within this fraction of it from the last
  /// sample): a clipped output is flat, a real fast rate is not.
  double saturation_flat_fraction = 1e-4;
  /// The true rate while clipped is taken as at most (1 + this)·range: a hand flick
  /// of the tool reaches about twice the GX2's ±300 °/s (choice).
  double saturation_rate_margin = 1.0;
  /// Clips whose bound stays within this (rad, ~6°) keep the track valid.
  double saturation_valid_max_rad = 0.1;
};

/// Defaults for N particles: the unknown-start noise schedule interpolated
/// (log-log) between ×10 over 52 s (5), ×4 over 20 s (20) and ×1.5 over 6 s (80),
/// clamped outside: the thesis' schedule shortened (measured on BROAD, see
/// kfpf_params.cpp).
KfPfParams kfpf_params_for(int particles);

} // namespace fastrack::fusion
