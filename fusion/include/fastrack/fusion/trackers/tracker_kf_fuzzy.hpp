// Tracker `kf-fuzzy` (algorithms.md §5 Option 2, thesis Ch. 5): an
// orientation KF on [q0 q1 q2 q3 ωx ωy ωz] measuring the gyro rates
// (H = [0 I3], (5-3..5-6), q normalised after each step); a position KF per
// fixed axis on [P V A] with the constant-acceleration model, gravity as the
// deterministic input Γu (5-11, 5-12) and two measurements: the balancer
// position and the rotated accelerometer reading. The fuzzy expert system:
// stationary state (Table 5-1, Rules 5-1..5-3: ω ← 0 and tilt correction),
// fastening (Rules 5-4..5-7), bolt identification (Rules 5-8..5-11) and the
// full orientation correction at each identified bolt (5-19, Rule 5-12).
#pragma once

#include <fastrack/fusion/calibration/initial_rest.hpp>
#include <fastrack/fusion/detectors/fastening_detector.hpp>
#include <fastrack/fusion/detectors/holder_watch.hpp>
#include <fastrack/fusion/detectors/stationary_detector_fuzzy.hpp>
#include <fastrack/fusion/tracker.hpp>
#include <fastrack/fusion/trackers/tracker_kf_fuzzy_bolt.hpp>

#include <Eigen/Core>

#include <memory>

namespace fastrack::fusion {

struct KfFuzzyParams {
  FuzzyStationaryParams stationary{}; ///< Table 5-1 (rates set from the station)
  AccelFasteningParams fastening{};   ///< Rules 5-4..5-7
  KfFuzzyBoltParams bolt{};           ///< Rules 5-8..5-11
  double gyro_bias_s = 1.0;           ///< Rules 6-1..6-3 at start, s (0: off)
  double b_ang = 3.0;                 ///< b_ang (5-5): process noise of ω, rad/s per √s (choice)
  double gyro_noise = 0.01;           ///< gyro measurement noise, rad/s (3DM-GX2 class, choice)
  double q_accel = 50.0;         ///< q_accel (5-13): process noise of A, m/s² per √s (choice)
  double accel_noise = 0.1;      ///< rotated accelerometer measurement noise, m/s² (choice)
  double position_noise = 0.002; ///< balancer measurement noise, m (choice; MPSE is worst case)
  double max_dt_s = 0.1;         ///< longer gaps are not integrated, s
};

/// One position-KF axis shares its covariance with the others: F, H, Q and R are the
/// same for x, y and z, so one Riccati recursion serves all three (only Γu differs).
struct KfFuzzyState {
  Eigen::Matrix<double, 7, 1> x_ori =
      Eigen::Matrix<double, 7, 1>::Zero(); ///< [q0 q1 q2 q3 ωx ωy ωz]
  Eigen::Matrix<double, 7, 7> p_ori = Eigen::Matrix<double, 7, 7>::Zero(); ///< its covariance
  Eigen::Matrix3d x_pos = Eigen::Matrix3d::Zero(); ///< column per axis: [P V A]ᵀ, fixed frame
  Eigen::Matrix3d p_pos = Eigen::Matrix3d::Zero(); ///< shared covariance of [P V A]
  TimeNs t_kf = 0;                                 ///< time of the position KF's state
  TimeNs t_imu = 0;
  bool started = false;
  bool oriented = false;
  bool positioned = false;
  double runtime_s = 0.0; ///< since the last full correction, without stationary time
  int fastenings = 0;
  /// Rule 5-11 pending: the provisional fastening, its tied bolts and the tip then.
  bool pending = false;
  int pending_index = 0;
  BoltIndex pending_bolt = kNoBolt;
  std::vector<BoltIndex> pending_tied;
  Eigen::Vector3d pending_tip{0, 0, 0};
};

class KfFuzzyTracker final : public Tracker {
public:
  KfFuzzyTracker(const StationModel& station, const KfFuzzyParams& params);

  std::string_view name() const override { return "kf-fuzzy"; }
  void reset(const TrackerInit& init) override;
  void update_imu(const ImuSample& sample) override;
  void update_position(const PositionSample& sample) override;
  const TrackState& state() const override { return out_; }
  void take_events(std::vector<BoltEvent>& out) override;

  const KfFuzzyState& filter_state() const { return state_; }
  void set_state(const KfFuzzyState& state) { state_ = state; }
  const KfFuzzyParams& params() const { return params_; }
  const std::vector<bool>& fastened() const { return fastened_; }

private:
  Eigen::Quaterniond orientation() const;
  void set_orientation(const Eigen::Quaterniond& q, double sigma_rad);
  void predict_position(TimeNs t);
  void identify_bolt(TimeNs t);
  void publish(TimeNs t, bool stationary, bool fastening);

  StationModel station_;
  KfFuzzyParams params_;
  KfFuzzyState state_;
  FuzzyStationaryDetector stationary_;
  AccelFasteningDetector fastening_;
  KfFuzzyBoltIdentifier bolts_;
  InitialRestEstimator initial_rest_;
  std::vector<bool> fastened_;
  TrackState out_;
  std::vector<BoltEvent> events_;
  HolderWatch holder_; ///< tool seated in its holder (§4.4.2): in_holder, re-anchoring
};

/// For make_tracker ("kf-fuzzy").
std::unique_ptr<Tracker> make_kf_fuzzy_tracker(const StationModel& station,
                                               const TrackerOptions& options);

} // namespace fastrack::fusion
