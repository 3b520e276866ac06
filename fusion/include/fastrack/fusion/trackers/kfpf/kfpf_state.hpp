// Everything the KF-PF changes per sample (VQF-style State): the particles as
// structure-of-arrays, the shared Riccati recursion, the window bookkeeping and
// the random source. `KfPf::set_state()` can put the filter anywhere.
#pragma once

#include <fastrack/fusion/calibration/attitude_from_motion.hpp>
#include <fastrack/fusion/calibration/initial_rest.hpp>
#include <fastrack/fusion/detectors/holder_watch.hpp>
#include <fastrack/fusion/detectors/rundown_arbiter.hpp>
#include <fastrack/fusion/detectors/stationary_detector_position.hpp>
#include <fastrack/fusion/tracker.hpp>
#include <fastrack/fusion/trackers/kfpf/balancer_drift.hpp>
#include <fastrack/fusion/trackers/kfpf/heading_consistency.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_position_filter.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_random.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_refiner.hpp>
#include <fastrack/fusion/trackers/kfpf/magnetic_heading.hpp>
#include <fastrack/fusion/types.hpp>

#include <array>
#include <cstddef>
#include <vector>

namespace fastrack::fusion {

/// N particles, one array per component so the per-sample loops vectorise.
struct ParticleArrays {
  std::array<std::vector<double>, 4> q;  ///< unit quaternion w, x, y, z (tool -> fixed)
  std::array<std::vector<double>, 3> p;  ///< KF position mean per fixed axis
  std::array<std::vector<double>, 3> v;  ///< KF velocity mean
  std::array<std::vector<double>, 3> a;  ///< KF acceleration mean
  std::array<std::vector<double>, 3> pc; ///< calculated (open-loop) position (6-4, 6-5)
  std::array<std::vector<double>, 3> vc; ///< calculated velocity
  std::vector<double> ape;               ///< accumulated position error of the window (6-10)
  std::vector<double> innovation;        ///< Σ‖z − P⁻‖² of the window's position updates
  std::vector<double> tape;              ///< total accumulated position error (6-20)
  std::vector<double> weight;
  std::vector<int> hypothesis; ///< index into KfPfState::hypotheses

  void resize(std::size_t n);
  std::size_t size() const { return ape.size(); }
  /// Copies particle `from` of `source` into slot `to`.
  void copy_from(const ParticleArrays& source, std::size_t from, std::size_t to);
  /// Particle i's orientation (tool -> fixed), and setting it.
  Eigen::Quaterniond orientation(std::size_t i) const {
    return {q[0][i], q[1][i], q[2][i], q[3][i]};
  }
  void set_orientation(std::size_t i, const Eigen::Quaterniond& o);
  /// Particle i placed anew (a re-spread, an anchor): orientation `o`, weight `w`, and
  /// nothing of the window's comparison yet.
  void place(std::size_t i, const Eigen::Quaterniond& o, double w);
  /// The calculated (open-loop) tracks restart from the KF's, (6-4, 6-5).
  void restart_calculated_tracks();
  /// The weighted mean orientation: the normalised weighted sum of the quaternions,
  /// each sign-aligned with particle `centre` (a good mean for a concentrated cloud).
  Eigen::Quaterniond mean_orientation(std::size_t centre) const;
};

/// One hypothesis of the bolt sequence since the last resolution (§3).
struct SequenceHypothesis {
  std::vector<BoltIndex> bolts; ///< bolts fastened under this hypothesis, oldest first
  BoltIndex current = kNoBolt;  ///< the bolt of the latest fastening
};

enum class KfPfPhase {
  Uninitialised, ///< waiting for the bias second (Rules 6-1..6-3)
  Tracking,
};

struct KfPfState {
  KfPfPhase phase = KfPfPhase::Uninitialised;
  ParticleArrays particles;
  ParticleArrays scratch;       ///< resampling target, swapped with `particles`
  std::vector<double> noise;    ///< 3N normal deviates of the current noise step
  double noise_elapsed_s = 0.0; ///< since the last noise step
  double tip_spread_m2 = 0.0;   ///< tip spread over the particles at the last window end
  SharedRiccati riccati;
  double innovation_variance = 1e-6; ///< S of the latest position update, m²
  ParticleRandom random;

  TimeNs t_first = 0; ///< first IMU sample
  TimeNs t_imu = 0;   ///< last IMU sample
  TimeNs t_kf = 0;    ///< time of the KF means
  bool have_imu = false;
  bool have_position = false;
  Eigen::Vector3d last_position{0, 0, 0};
  TimeNs t_last_position = 0;

  // Rules 6-1..6-3 and the tilt of the first rest; gyro_bias is its bias once over.
  InitialRestEstimator initial_rest;
  Eigen::Vector3d gyro_bias{0, 0, 0};
  Eigen::Vector3d previous_gyro{0, 0, 0};
  /// An unknown start's tilt when there was no rest (KfPfParams::attitude_from_motion).
  AttitudeFromMotionState attitude;
  /// The start found no rest: the bias is the motion's fit, known to gyro_bias_sigma,
  /// and the particles take the refiner's estimate as it improves.
  bool bias_from_motion = false;
  Eigen::Vector3d gyro_bias_sigma{0, 0, 0};

  // Rule 6-4; `stationary` and `imu_moving` are its latest verdicts.
  PositionStationaryDetector rest;
  bool stationary = false;
  bool knocked = false; ///< within a knock's impulse (KfPfParams::impulse_jerk)
  TimeNs knocked_until = 0;
  bool have_force = false;
  Eigen::Vector3d previous_force{0, 0, 0};
  Eigen::Vector3d last_steady_force{0, 0, 0};
  bool imu_moving = false;  ///< this sample broke Rule 6-4's IMU limits
  bool translating = false; ///< the balancer moved over the last translation period
  Eigen::Vector3d translation_ref{0, 0, 0};
  TimeNs t_translation_ref = 0;
  bool have_translation_ref = false;
  TimeNs t_last_imu_motion = 0;      ///< the latest sample with imu_moving
  double disturbance_motion_s = 0.0; ///< time of imu_moving samples in the current disturbance
  Eigen::Quaterniond disturbance_turn = Eigen::Quaterniond::Identity(); ///< turned through it
  bool initial_rest_over = false;
  bool pending_fastening = false; ///< a fastening onset in a disturbance of the initial rest
  bool fastening_at_bolt = false; ///< the latest fastening began within a bolt's gate
  bool on_bolt = false;           ///< a rundown is on (KfPfParams::hold_on_bolt): ω held at 0

  // The balancer's slow error (KfPfParams::balancer_drift). The particles' positions
  // are of the corrected point, reading − offset.
  BalancerDrift balancer_drift;
  bool seat_measured = false; ///< this seating in the holder has measured the error
  bool rest_broken = false;   ///< the reading left the rest point: no rest until still again

  double window_elapsed_s = 0.0;  ///< moving time in the current window
  double window_length_s = 1.0;   ///< ΔT_s of the current window
  double moving_time_s = 0.0;     ///< since initialisation, for the noise schedule
  std::size_t best = 0;           ///< particle with the highest weight at the last resampling
  bool orientation_known = false; ///< false until a window or a bolt fixed it (unknown init)
  /// A known start, the holder or a bolt fixed the heading since the last unknown
  /// start or re-spread (windows alone leave it open to a wrong choice).
  bool heading_anchored = false;

  // The measurements against the cloud (KfPfParams::contradiction_nis).
  double contradiction = 0.0;            ///< the windows' best normalised innovation, averaged
  int respreads = 0;                     ///< times the cloud was re-spread in heading for it
  long resamplings = 0;                  ///< pools resampled (their effective sample size fell)
  HeadingConsistencyState heading_check; ///< KfPfParams::heading_check
  MagneticHeadingState magnetometer;     ///< KfPfParams::magnetometer

  // The unobserved heading (KfPfParams::heading_unobserved_s).
  double unobserved_s = 0.0; ///< motion without translation since the heading was last seen
  double reobserved_s = 0.0; ///< translation since it went unobserved
  bool heading_unobserved = false;

  // Gyro saturation (KfPfParams::saturation_fraction).
  bool saturated = false;                   ///< the latest sample was clipped
  Eigen::Vector3d saturation_axis{0, 0, 0}; ///< Σ sign·axis of the clipped components, tool frame
  long saturated_samples = 0;               ///< since the start
  double saturated_time_s = 0.0;            ///< length of the current clipped run
  Eigen::Vector3d previous_raw_gyro{0, 0, 0}; ///< the last reading, IMU frame
  bool reacquiring = false;                   ///< re-spread after saturation, not yet re-anchored
  double reacquire_start_s = 0.0;             ///< moving_time_s at the re-spread

  // Bolt identification (§3).
  std::vector<SequenceHypothesis> hypotheses; ///< one entry (empty) when unambiguous
  std::vector<BoltIndex> identified;          ///< resolved sequence so far
  std::vector<BoltIndex> provisional;         ///< bolts output for fastenings not yet resolved
  std::vector<BoltIndex> candidates;          ///< gate result of the latest fastening
  int fastenings = 0;

  // The converged mode (kfpf_refiner.hpp): an error-state filter about the cloud.
  RefinerState refiner;
  Eigen::Quaterniond cloud_mean = Eigen::Quaterniond::Identity(); ///< at the last window end
  Eigen::Matrix3d cloud_cov = Eigen::Matrix3d::Zero(); ///< its spread, fixed frame, rad²

  // What the tracker was started with, and what it keeps between samples besides.
  TrackerInit init;       ///< as reset() resolved it (the holder's pose for InitMode::Holder)
  std::uint64_t seed = 1; ///< of `random`, at every reset
  HolderWatch holder;     ///< tool seated in its holder (§4.4.2): in_holder, re-anchoring
  RundownArbiter rundown; ///< which rundowns identify a bolt
  std::vector<BoltEvent> events; ///< produced since the last take_events()
  TrackState out;                ///< the latest published state
};

} // namespace fastrack::fusion
