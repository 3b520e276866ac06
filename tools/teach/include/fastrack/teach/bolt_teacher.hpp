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
// stays the tracker's). Pure: no clock, no I/O; the tracker states carry their own time.
#pragma once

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
};

} // namespace fastrack::teach
