// "Tool seated in its holder" for the position-aided trackers (architecture.md,
// "The interlock policy": the holder ends and starts a cycle, and re-anchors
// the orientation; thesis §4.4.2). Seated needs, continuously for seat_time_s:
// the tracker's own stationary state, the tilt of Rule 4-3 (HolderDetector),
// and the tip, placed with the seated pose on the balancer's tracked point,
// within radius_m of the holder's tip. Leaving is prompt: the first sample with
// the tip outside the radius or with motion (a rate, or a specific force off
// the seated mean) unseats it, since taking the tool out starts the next cycle.
// Times are sample times: no clock is read.
#pragma once

#include <fastrack/fusion/detectors/holder_detector.hpp>
#include <fastrack/fusion/detectors/stationary_detector.hpp>
#include <fastrack/fusion/station_model.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>

namespace fastrack::fusion {

struct HolderWatchParams {
  /// Tip within this distance of the holder's tip, m. 30 mm (choice): the balancer's
  /// worst case (MPSE, 7 mm) plus the tilt tolerance of Rule 4-3 over the tip lever
  /// (0.2 m/s² ≈ 1.2° · 0.17 m ≈ 3.5 mm) plus the holder's seat play leave about
  /// 12 mm; 30 mm is twice that and still far inside the distance to any bolt (the
  /// bundled stations keep the holder ≥ 0.2 m from the plate's bolts).
  double radius_m = 0.030;
  /// The conditions must hold continuously this long before seated, s: a pause
  /// next to the holder is not a seating (on top of the tracker's own still time).
  double seat_time_s = 0.3;
  /// Seated: a bias-corrected rate above this on any axis is the tool being taken, rad/s
  /// (≈ 6°/s: well above a resting 3DM-GX2's noise, well below a hand's lift).
  double leave_rate = 0.1;
  /// Seated: the specific force off the seated mean by more than this on any axis, m/s²
  /// (≈ 5σ of a resting 3DM-GX2's noise; a lift starts with more).
  double leave_force = 0.5;
  /// Seated: the tracked point this far from its own slow average, m. A smooth lift
  /// (minimum jerk, < 0.5 m/s²) shows here first; the average follows the balancer's
  /// slowly varying error (thesis Fig. 6-15: ≤ 7 mm at ≤ 0.3 rad/s, ≈ 2 mm/s) with a lag
  /// of rate·τ ≈ 1 mm, well below this (choice: 4 mm).
  double leave_distance_m = 0.004;
  /// Time constant of that average, s.
  double rest_average_s = 0.5;
  /// While seated the pose is re-anchored again this often, s: the stationary mean
  /// grows, φ (4-29) gets better, and a tracker that started seated gets anchored
  /// once it has finished its own initialisation.
  double reanchor_period_s = 1.0;
  /// 1σ about the tool z-axis left in the anchored orientation, rad (0.5°, choice:
  /// φ from a ≥ 0.3 s stationary mean of the horizontal specific force).
  double phi_sigma = 0.0087;
  /// 1σ of the tilt left in the anchored orientation, rad (the averaged gravity direction).
  double tilt_sigma = 0.003;
  /// Seating needs the balancer's tracked point (the tip test). A tracker with no
  /// balancer (imu-mag, thesis Option 1) turns it off: the tilt of Rule 4-3, the
  /// stillness and the seat time decide, as the thesis' holder reset does.
  bool need_position = true;
  HolderParams tilt{};
};

/// One sample's view of the tracker, all in the tracker's own terms.
struct HolderInputs {
  TimeNs t = 0;
  bool stationary = false;             ///< the tracker's own stationary state
  Eigen::Vector3d mean_force{0, 0, 0}; ///< stationary mean specific force, tool frame, m/s²
  Eigen::Vector3d force{0, 0, 0};      ///< this sample's specific force, tool frame, m/s²
  Eigen::Vector3d rate{0, 0, 0};       ///< this sample's bias-corrected rate, tool frame, rad/s
  bool have_position = false;
  Eigen::Vector3d position{0, 0, 0}; ///< tracked point (balancer), fixed frame, m
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity(); ///< the tracker's, tool -> fixed
};

struct HolderWatchState {
  bool seated = false;
  bool candidate = false;                 ///< the seating conditions hold now
  TimeNs candidate_since = 0;             ///< ... since this sample
  TimeNs last_anchor = 0;                 ///< the latest re-anchoring
  Eigen::Vector3d seated_force{0, 0, 0};  ///< the stationary mean while seated, tool frame
  Eigen::Vector3d rest_position{0, 0, 0}; ///< slow average of the tracked point while seated
  TimeNs t_last = 0;                      ///< the previous sample
  HolderResult pose;                      ///< the seated pose, tilt from the measured gravity
};

class HolderWatch {
public:
  /// No holder (a station without one, or a tracker's state before its reset()).
  HolderWatch() = default;
  explicit HolderWatch(const StationModel& station, const HolderWatchParams& params = {});

  /// False when the station has no holder: then never seated.
  bool available() const { return detector_.has_value(); }
  /// One IMU sample. True when the tracker should re-anchor its orientation to pose() now.
  bool update(const HolderInputs& in);
  /// For a tracker without a stationary state (the EKF): Rule 4-1 on this watch's own
  /// detector fills `stationary` and `mean_force` from `force` and `rate`, then update().
  bool update_with_own_stillness(HolderInputs in);

  bool seated() const { return state_.seated; }
  /// The seated pose: R_holder·Rz(φ) (4-30), its tilt matched to the measured gravity.
  const HolderResult& pose() const { return state_.pose; }
  const HolderWatchParams& params() const { return params_; }
  const HolderWatchState& state() const { return state_; }
  void reset();

private:
  bool seating_conditions(const HolderInputs& in, HolderResult& pose) const;
  /// `dt`: since the previous sample, s. Updates the slow rest average.
  bool leaving(const HolderInputs& in, double dt);

  HolderWatchParams params_;
  Eigen::Vector3d holder_tip_{0, 0, 0};
  Eigen::Vector3d tip_offset_{0, 0, 0};
  std::optional<HolderDetector> detector_;
  ImuStationaryDetector still_;
  HolderWatchState state_;
};

} // namespace fastrack::fusion
