// The baseline the KF-PF is compared with (algorithms.md §5, "Baseline — EKF"):
// a standard error-state EKF. Nominal state: orientation q (tool -> fixed),
// position p and velocity v of the tracked point, gyro bias, optional
// accelerometer bias; error state [δp δv δθ δb_g δb_a] with δθ in the fixed
// frame (q_true = exp(δθ) ⊗ q). Strapdown propagation with every IMU sample,
// a position update with every balancer sample.
#pragma once

#include <fastrack/fusion/calibration/initial_rest.hpp>
#include <fastrack/fusion/detectors/holder_watch.hpp>
#include <fastrack/fusion/tracker.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fastrack::fusion {

struct EkfParams {
  double gyro_noise = 2e-4;     ///< rate noise density, rad/s/√Hz
  double accel_noise = 0.05;    ///< specific-force noise density, m/s²/√Hz (covers scale errors)
  double gyro_bias_walk = 2e-5; ///< rad/s²/√Hz
  double accel_bias_walk = 2e-3;         ///< m/s³/√Hz
  bool estimate_accel_bias = true;       ///< include δb_a in the state
  double position_noise_m = 0.002;       ///< 1σ of a balancer position
  double known_init_sigma = 0.005;       ///< rad, attitude 1σ for a known start
  double unknown_yaw_sigma = 3.0;        ///< rad, heading 1σ for an unknown start
  double initial_gyro_bias_sigma = 2e-3; ///< rad/s, after the rest second
  double initial_accel_bias_sigma = 0.1; ///< m/s²
  double bias_time_s = 1.0; ///< gyro bias and tilt from the first rest second (Rules 6-1..6-3)
};

struct EkfState {
  bool initialised = false;
  bool have_imu = false;
  bool have_position = false;
  TimeNs t_first = 0;
  TimeNs t_imu = 0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p{0, 0, 0};
  Eigen::Vector3d v{0, 0, 0};
  Eigen::Vector3d gyro_bias{0, 0, 0};
  Eigen::Vector3d accel_bias{0, 0, 0};
  Eigen::Matrix<double, 15, 15> cov = Eigen::Matrix<double, 15, 15>::Zero();
  InitialRestEstimator initial_rest; ///< Rules 6-1..6-3 and the first tilt
  Eigen::Vector3d last_position{0, 0, 0};
};

class Ekf final : public Tracker {
public:
  Ekf(const StationModel& station, const EkfParams& params);

  std::string_view name() const override { return "ekf"; }
  void reset(const TrackerInit& init) override;
  void update_imu(const ImuSample& sample) override;
  void update_position(const PositionSample& sample) override;
  const TrackState& state() const override { return out_; }
  void take_events(std::vector<BoltEvent>& out) override { (void)out; }

  const EkfParams& params() const { return params_; }
  const EkfState& filter_state() const { return st_; }
  void set_state(const EkfState& state) { st_ = state; }

private:
  void initialise();
  void publish(TimeNs t);

  StationModel station_;
  EkfParams params_;
  TrackerInit init_;
  EkfState st_;
  TrackState out_;
  HolderWatch holder_; ///< tool seated in its holder (§4.4.2): in_holder, re-anchoring
};

} // namespace fastrack::fusion
