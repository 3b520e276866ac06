// Teach-in of bolt positions: the person puts the tool tip on a bolt and holds still.
// From the tracker's output the teacher finds still windows (every tip sample within
// still_radius_m of the window's mean), and once one has lasted window_s it records the
// bolt: the mean tip position over the window with its spread, and the mean tool z-axis
// (the bolt axis, the way the tool meets it). It then waits for the tip to leave
// (depart_m) before it records another bolt, and ignores stillness near the holder.
// The tilt of each hold comes from the accelerometer, not the tracker, where the
// specific force is given: at rest it measures gravity alone, so the window's mean
// force gives the tool's "up" in its own frame. The accelerometer's own offset (bias and
// what misalignment adds at that pose) is measured beforehand with the tool seated
// still in its holder, whose pose the tracker knows: offset = mean(f - Rᵀ g e_z). The
// hold's orientation is then the tracker's turned by the smallest rotation that makes
// its up agree with the measured one (a rotation about a horizontal axis: the heading
// stays the tracker's).
// The heading of each hold is the tracker's corrected by the balancer, where its readings
// are given. With no bolt to re-anchor it, the tracker's heading drifts after the holder
// (the gyro's scale error on every turn, its bias walk, the filter's own heading pulls:
// up to 1.4° over a twelve-bolt teach-in, 4 mm at the tip). Each move between two bolts
// measures that error: the balancer's horizontal acceleration against the specific force
// turned by the tracked orientation (fusion/trackers/kfpf/heading_consistency.hpp), with
// the force's offset taken at the rest the move started from, so that it starts from
// zero acceleration; a move from rest to rest has zero mean acceleration, so a constant
// force error drops out. One move measures it to about 0.6–0.9° (the accelerometer's scale
// and misalignment errors against a hand's 0.3–0.7 m/s²), so the moves are combined: a
// scalar Kalman filter of the tracker's heading error, zero in the holder, walking
// between bolts with the turns and the time, updated by each move. The hold is turned by
// the estimate about the vertical through the tracked point. The move from the holder
// does not measure: the holder's offset, at its tilt, does not hold for a tool turned
// upright (0.05 m/s² of scale and misalignment error, a tenth of the hand's acceleration).
// Pure: no clock, no I/O; the tracker states carry their own time.
#pragma once

#include <fastrack/fusion/trackers/kfpf/heading_consistency.hpp>
#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

#include <optional>

namespace fastrack::teach {

struct TeachParams {
  double window_s = 0.8;         ///< still window recorded (at least 0.5 s, issue 14)
  double still_radius_m = 0.002; ///< every tip sample of the window this close to its mean
  double depart_m = 0.025;       ///< the tip must move this far away before the next bolt
  double holder_radius_m = 0.06; ///< stillness this close to the holder's tip is not a bolt
  double gravity = 9.8036;       ///< m/s², the station's
  /// Seated in the holder and still for at least this long before its offset is used
  /// (0.5 s of 1.5 mg noise: 0.01° of tilt).
  double holder_rest_s = 0.5;
  /// The balancer's heading over each move (see above): one move's sums, never
  /// forgotten within it; min_accel_ms2 and min_coherence decide whether it measures.
  fusion::HeadingConsistencyParams heading = balancer_heading_defaults();
  /// One move's measurement of the heading error, 1σ, degrees. The coherence's own σ
  /// does not see the force's systematic errors. Over 150 moves of 17 simulated
  /// sessions one move was off by 0.6° RMS, but not independently from move to move
  /// (a session's accelerometer misalignment is the same for all): taken as 0.9°.
  double move_heading_sigma_deg = 0.9;
  /// The tracker's heading error walks between bolts: with the turns (the gyro's scale
  /// error, 1σ, the 3DM-GX2's 0.3 % class) and with time (bias walk and the filter's
  /// own pulls, °/√s: 0.4° over a minute).
  double gyro_scale_sigma = 0.003;
  double heading_walk_deg_per_sqrt_s = 0.05;

  static fusion::HeadingConsistencyParams balancer_heading_defaults() {
    fusion::HeadingConsistencyParams p;
    p.memory_s = 1e9;      // no forgetting within a move
    p.min_accel_ms2 = 0.1; // a teach-in's moves are gentle (0.2–1.2 m/s² RMS)
    p.sigma_floor_rad = 0.0;
    return p;
  }
};

struct TaughtBolt {
  Eigen::Vector3d position{0, 0, 0}; ///< mean tip, fixed frame, m
  Eigen::Vector3d axis{0, 0, 1};     ///< mean tool z-axis, unit
  double spread_m = 0.0;             ///< RMS distance of the window's tips from the mean
  double axis_spread_deg = 0.0;      ///< RMS angle of the window's axes from the mean
  double window_s = 0.0;
  int samples = 0;
  TimeNs t = 0; ///< end of the window
  /// The tilt came from the accelerometer (with the holder's offset), by this much
  /// from the tracker's; false: the tracker's orientation as it was.
  bool tilt_from_accelerometer = false;
  double tilt_correction_deg = 0.0;
  /// The heading was turned onto the balancer's by this much (the move measured it);
  /// false: the tracker's heading as it was (no balancer readings, or too little
  /// horizontal acceleration, or an incoherent move).
  bool heading_from_balancer = false;
  double heading_correction_deg = 0.0;
  double heading_sigma_deg = 0.0; ///< 1σ of the estimate
};

class BoltTeacher {
public:
  /// Throws std::invalid_argument for a window shorter than 0.5 s.
  explicit BoltTeacher(TeachParams params = {},
                       std::optional<Eigen::Vector3d> holder_tip = std::nullopt);

  /// One tracker output. A bolt when a still window completes.
  std::optional<TaughtBolt> update(const TrackState& state);
  /// The same with the sample's specific force in the tool frame (m/s²): the holds'
  /// tilt from the accelerometer once the holder has given its offset.
  std::optional<TaughtBolt> update(const TrackState& state, const Eigen::Vector3d& force_tool);
  /// One balancer reading of the tracked point (fixed frame, m), in time order with
  /// the tracker states: each hold's heading from the move before it.
  void balancer(const Eigen::Vector3d& point, TimeNs t);
  /// The accelerometer's offset measured in the holder, when there has been a rest there.
  std::optional<Eigen::Vector3d> accel_offset() const;
  /// Records the next still window even where the last bolt was (re-teaching it).
  void rearm();
  /// How long the tip has been still in the current window, s.
  double still_s() const;
  bool waiting_to_depart() const { return !armed_; }

private:
  std::optional<TaughtBolt> step(const TrackState& state, const Eigen::Vector3d* force_tool);
  void restart(const TrackState& state, const Eigen::Vector3d* force_tool);
  void holder_rest(const TrackState& state, const Eigen::Vector3d* force_tool);
  void level(TaughtBolt& bolt) const;
  void turn_heading(TaughtBolt& bolt);
  void add_move(const TrackState& state, const Eigen::Vector3d* force_tool);
  void add_rest(const TrackState& state, const Eigen::Vector3d* force_tool);

  TeachParams params_;
  std::optional<Eigen::Vector3d> holder_tip_;
  bool armed_ = true;
  Eigen::Vector3d last_recorded_{0, 0, 0};
  // The current window: sums for the mean and spread.
  bool open_ = false;
  TimeNs start_ = 0;
  TimeNs last_t_ = 0;
  int n_ = 0;
  Eigen::Vector3d sum_{0, 0, 0};
  double sum_sq_ = 0.0;
  Eigen::Vector3d axis_sum_{0, 0, 0};
  Eigen::Vector3d position_sum_{0, 0, 0}; ///< tracked point
  Eigen::Vector4d orientation_sum_{0, 0, 0, 0};
  Eigen::Vector3d force_sum_{0, 0, 0};
  int force_n_ = 0;
  // The current (or last) rest in the holder: sums of f - Rᵀ g e_z.
  bool seated_ = false;
  TimeNs seated_since_ = 0;
  TimeNs seated_last_ = 0;
  Eigen::Vector3d offset_sum_{0, 0, 0};
  int offset_n_ = 0;
  // The balancer's heading: the running sums, and their copy when the window opened
  // (the move that ended there, not the stillness after it).
  fusion::HeadingConsistency heading_;
  fusion::HeadingConsistencyState move_;
  fusion::HeadingConsistencyState move_at_window_;
  std::optional<Eigen::Vector3d> rest_offset_; ///< at the last bolt's rest
  // The window's second half: the rest's force and orientation.
  Eigen::Vector3d rest_force_sum_{0, 0, 0};
  Eigen::Vector4d rest_orientation_sum_{0, 0, 0, 0};
  int rest_n_ = 0;
  TimeNs last_state_t_ = 0;
  bool have_balancer_ = false;
  Eigen::Quaterniond last_orientation_ = Eigen::Quaterniond::Identity();
  // The scalar filter of the tracker's heading error (true − tracked), rad.
  double heading_error_ = 0.0;
  double heading_variance_ = 0.0;
  bool heading_measured_ = false;
  double turned_rad_ = 0.0; ///< |turn| about the vertical since the last bolt
  TimeNs heading_t_ = 0;    ///< of the last prediction
};

} // namespace fastrack::teach
