// The KF-PF tracker (algorithms.md §5, Option 3; thesis Ch. 6): a particle
// filter over the orientation whose particles each carry a position Kalman
// filter; the likelihood compares each particle's open-loop calculated track
// with its KF track over a window (6-10, 6-15). Bolts are identified per
// particle with a multi-hypothesis sequence (§3, 6-18..6-22) and fix the
// orientation at contact (§4, 5-19).
#pragma once

#include <fastrack/fusion/detectors/holder_watch.hpp>
#include <fastrack/fusion/detectors/rundown_arbiter.hpp>
#include <fastrack/fusion/tracker.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_params.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_state.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fastrack::fusion {

class KfPf final : public Tracker {
public:
  KfPf(const StationModel& station, const KfPfParams& params, std::uint64_t seed = 1);

  std::string_view name() const override { return "kfpf"; }
  void reset(const TrackerInit& init) override;
  void update_imu(const ImuSample& sample) override;
  void update_position(const PositionSample& sample) override;
  void update_tool(const ToolRunEvent& event) override;
  const TrackState& state() const override { return st_.out; }
  void take_events(std::vector<BoltEvent>& out) override;

  const KfPfParams& params() const { return params_; }
  const StationModel& station() const { return station_; }
  /// Everything that changes: set_state(filter_state()) puts the filter back exactly.
  const KfPfState& filter_state() const { return st_; }
  void set_state(const KfPfState& state) { st_ = state; }
  /// Particle i's orientation (tool -> fixed).
  Eigen::Quaterniond particle(std::size_t i) const;
  /// Bolts identified so far, resolved sequence (provisional ones excluded).
  const std::vector<BoltIndex>& identified_sequence() const { return st_.identified; }

private:
  /// The cloud starts with the gyro's `bias` (the rest's, or the motion's): about the
  /// motion's `fit` where there is one, else as the init says, the tilt from the
  /// rest's `mean_force`.
  void finish_initialisation(const Eigen::Vector3d& mean_force, const Eigen::Vector3d& bias,
                             const AttitudeFromMotionResult* fit);
  /// The cloud about a fit of the attitude from motion: its heading to ±3σ, its tilt.
  /// True when that is the whole circle (the motion did not show the heading).
  bool draw_about_motion_fit(const AttitudeFromMotionResult& fit);
  /// The start-up rest lasted at least half of bias_time_s (undisturbed samples).
  bool found_rest() const;
  /// An unknown start whose rest was too short to give the tilt (attitude_from_motion).
  bool start_without_rest() const;
  /// A holder start whose rest really was in the holder: its tilt and the balancer's
  /// point are the seated ones.
  bool started_in_holder() const;
  void draw_particles(const Eigen::Quaterniond& centre, double sigma, bool spread_yaw,
                      const Eigen::Vector3d& mean_force);
  void step_particles(const Eigen::Vector3d& omega, const Eigen::Vector3d& force, double dt,
                      TimeNs t);
  void predict_means(double dt);
  void apply_process_noise(double dt);
  double tip_spread() const;
  void end_window();
  void publish(TimeNs t);
  double noise_scale() const;
  bool track_saturation(const Eigen::Vector3d& raw_gyro);
  void respread_after_saturation();
  /// The cloud's weighted mean orientation and spread (fixed frame) into st_.
  void measure_cloud();
  /// The window's best particle against its expected innovation (contradiction_nis);
  /// true when the cloud was re-spread.
  bool check_contradiction(double min_innovation);
  void respread_heading();
  /// Rotation without translation leaves the heading unobserved (heading_unobserved_s).
  void track_heading_observation(double dt);
  void heading_observed();
  /// A heading measurement, as the correction δψ about the fixed vertical with its
  /// 1σ: a Kalman update of the refiner, and a pull of `cloud_gain` of it on the
  /// cloud. Returns the correction the output's heading took.
  double correct_heading(double correction, double sigma, double cloud_gain);
  /// The balancer's heading against the tracked one (heading_consistency.hpp), as a
  /// measurement, at the end of a window of window_s.
  void apply_heading_check(double window_s);
  /// Every particle turned by `angle` about the fixed vertical (q ← Rz·q).
  void rotate_cloud(double angle);
  /// The orientation the heading check integrates with: the output's (the refiner's),
  /// else the best particle's.
  Eigen::Quaterniond heading_reference() const;
  /// Seeds the refiner from the cloud (its mean, its spread at least the floors).
  void seed_refiner_from_cloud(bool keep_biases);
  /// After a window: engage the refiner, or fall back to the cloud when they disagree.
  void check_refiner();

  StationModel station_;
  KfPfParams params_;
  KfPfState st_;
  ErrorStateRefiner refiner_;
  HeadingConsistency heading_check_;
  AttitudeFromMotion attitude_;
  MagneticHeading magnetic_;
};

} // namespace fastrack::fusion
