// Tracker `imu-mag` (algorithms.md §5 Option 1, thesis Ch. 4): strapdown
// integration of the IMU with an expert system — ZUPT at rest
// (P ← P − V·Δt/2, V ← 0, ω ← 0, tilt correction (4-23..4-26), Rule 4-2),
// holder reset (§4.4.2), fastening detection (Rules 4-3..4-10 with the
// magnetometer, else 5-4..5-7), bolt identification by axis within 15° (4-31)
// then least tip error (Rule 4-11), and the position reset from the bolt (4-33).
// The balancer is not used: update_position() is ignored.
#pragma once

#include <fastrack/fusion/calibration/initial_rest.hpp>
#include <fastrack/fusion/detectors/fastening_detector.hpp>
#include <fastrack/fusion/detectors/fastening_detector_mag.hpp>
#include <fastrack/fusion/detectors/holder_watch.hpp>
#include <fastrack/fusion/detectors/stationary_detector.hpp>
#include <fastrack/fusion/tracker.hpp>

#include <memory>
#include <optional>

namespace fastrack::fusion {

struct ImuMagParams {
  ImuStationaryParams stationary{};   ///< Rule 4-1 (gravity and rate are set from the station)
  AccelFasteningParams fastening{};   ///< Rules 5-4..5-7, when there is no magnetometer
  MagFasteningParams fastening_mag{}; ///< Rules 4-3..4-10
  HolderParams holder{};              ///< §4.4.2
  bool use_magnetometer = true;       ///< Rules 4-3..4-10 when samples carry the field
  double axis_gate_deg = 15.0;        ///< (4-31): bolt axis within this of the tool axis, degrees
  /// Rules 6-1..6-3: the tool rests this long at start and the gyro mean is its bias, s (0: off).
  double gyro_bias_s = 1.0;
  /// Accelerometer error behind tip_sigma: σ = ½·this·τ², τ since the last reset, m/s² (choice).
  double accel_error = 0.05;
  double max_dt_s = 0.1; ///< a longer gap between samples is not integrated, s
  /// On leaving rest, the specific force of this many seconds before, less the rest
  /// average, is integrated into V: Rule 4-1 notices a gentle start late (choice), s.
  double departure_lookback_s = 0.3;
  /// At a fastening's onset the state is rolled back this far before the ZUPT and bolt
  /// identification: the vibration before the detecting peak is not motion (choice), s.
  double fastening_rollback_s = 0.11;
};

struct ImuMagState {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity(); ///< tool -> fixed
  Eigen::Vector3d v{0, 0, 0}; ///< tracked point velocity, fixed frame, m/s
  Eigen::Vector3d p{0, 0, 0}; ///< tracked point, fixed frame, m
  TimeNs t_last = 0;
  bool started = false;                ///< a sample has been seen
  bool oriented = false;               ///< orientation known (else set from the first sample)
  TimeNs last_velocity_correction = 0; ///< Δt of (4-27) runs from here
  TimeNs last_position_reset = 0;      ///< holder or bolt: tip_sigma grows from here
  bool was_still = false;              ///< V held at zero on the previous sample
  bool was_stationary = false;
  Eigen::Vector3d rest_accel{0, 0, 0}; ///< the last rest's average specific force, tool frame
  int fastenings = 0;
};

/// One past state, for the fastening rollback.
struct ImuMagHistory {
  TimeNs t = 0;
  Eigen::Vector3d p{0, 0, 0};
  Eigen::Vector3d v{0, 0, 0};
};

class ImuMagTracker final : public Tracker {
public:
  ImuMagTracker(const StationModel& station, const ImuMagParams& params);

  std::string_view name() const override { return "imu-mag"; }
  void reset(const TrackerInit& init) override;
  void update_imu(const ImuSample& sample) override;
  void update_position(const PositionSample&) override {}
  const TrackState& state() const override { return out_; }
  void take_events(std::vector<BoltEvent>& out) override;

  const ImuMagState& filter_state() const { return state_; }
  void set_state(const ImuMagState& state) { state_ = state; }
  const ImuMagParams& params() const { return params_; }

private:
  void zero_velocity(TimeNs t);
  void identify_bolt(TimeNs t);
  void publish(TimeNs t, bool stationary, bool fastening, bool in_holder);

  StationModel station_;
  ImuMagParams params_;
  ImuMagState state_;
  ImuStationaryDetector stationary_;
  AccelFasteningDetector fastening_;
  MagFasteningDetector fastening_mag_;
  InitialRestEstimator initial_rest_;
  HolderWatch holder_; ///< the trackers' one holder watch, here without a position
  SampleWindow<Eigen::Vector3d> recent_accel_; ///< tool frame, for the departure lookback
  SampleWindow<ImuMagHistory> history_;        ///< for the fastening rollback
  TrackerInit init_{};
  TrackState out_;
  std::vector<BoltEvent> events_;
};

/// For make_tracker ("imu-mag").
std::unique_ptr<Tracker> make_imu_mag_tracker(const StationModel& station,
                                              const TrackerOptions& options);

/// Smallest angle between two axes, degrees (4-31).
double axis_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

} // namespace fastrack::fusion
