// A rundown from the IMU and the balancer together, for when the tool
// controller does not say (offline sessions without tool.log, a controller
// that reports no RUNNING).
//
// The physical signature: during a rundown the socket is seated on the bolt and
// the operator holds the tool still against the reaction torque, while the motor
// shakes the IMU. So a rundown is vibration *while the tool is held still*:
//  - vibration: the specific force departs from its slow mean (a high-pass; the mean
//    turns with the gyro's rate, so a turn of the tool, which tilts gravity in the
//    tool's frame, is not taken for vibration; while the tool moves the mean follows
//    the force itself, so the end of a move leaves no residue in it) by
//    more than `active_accel` — whatever the spectrum (broadband, motor and gear
//    tones aliased at the sample rate, the impulses of a pulse tool), since the
//    test is on the departure's size, not on peaks or a frequency;
//  - held still: the balancer, which does not see the vibration (sub-millimetre at
//    hundreds of Hz), has moved less than `still_travel_m` over `still_window_s`.
//    A hand that moves accelerates the tool too, but then the balancer moves with
//    it; an accelerometer reading of 1 m/s² for 0.3 s that the balancer does not
//    corroborate is not motion (it would move the tool 45 mm). Nor does a held tool
//    turn: the gyro's slow mean (vibration averages out of it) stays under
//    `still_rate`; a hand turning the tool about the balancer's point fails that.
// Free-run in the air fails the second test (the tool moves while it spins); a
// knock on the case lasts a few samples, less than `onset_active_s`.
// A hand that starts to move shows its acceleration at once but its travel only as
// ½at², so the evidence is confirmed: once `onset_active_s` of vibrating-and-still
// samples fell in the last `evidence_window_s`, the rundown starts if the tool then
// stays within `confirm_travel_m` of that point for `confirm_s` (0.5 m/s² of hand
// acceleration moves it 7 mm in 0.17 s) and its vibrating samples, evidence and
// confirmation together, last longer than two knocks ring (`knock_ring_s`); the last
// of them may come before the confirmation ends, as in a short rundown at the least
// amplitude, which is over before it is confirmed. It goes on through pauses (pulse tools,
// stick-slip) and ends after `bridge_s` without one, or when the tool leaves the point where it
// started (`leave_travel_m`). No allocation; no clock.
#pragma once

#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

#include <array>
#include <cstddef>

namespace fastrack::fusion {

struct RundownDetectorParams {
  /// Time constant of the slow mean the vibration departs from, s. Longer than a hand's
  /// slow turn at a bolt, shorter than a move: 0.5 s passes a 1 Hz alias at 95 %.
  double reference_tau_s = 0.5;
  /// |f − mean f| above this is a vibrating sample, m/s². The sensor's noise is ~0.02;
  /// a hand held still departs by < 0.1; a rundown's 1 m/s² RMS (the least expected)
  /// exceeds 0.5 in ~80 % of its samples.
  double active_accel = 0.5;
  double evidence_window_s = 0.3; ///< the window the vibrating samples are counted in, s
  /// Vibrating-and-still time in the window for an onset, s: a knock rings 10–30 ms.
  double onset_active_s = 0.05;
  /// The evidence is confirmed over this long, s: the rundown's onset comes this much
  /// after the evidence sufficed (0.3 s rundowns: evidence ~0.08 s + this < 0.3 s; at
  /// 1 m/s² with a pulse tool the evidence comes late and the onset just after the end).
  double confirm_s = 0.12;
  /// The longest a knock on the case rings, s (10–30 ms, BROAD's tapping trials): a
  /// rundown's vibrating samples, evidence and confirmation together, last longer than
  /// two knocks ring.
  double knock_ring_s = 0.03;
  /// ...during which the balancer stays within this of where the evidence sufficed, m.
  double confirm_travel_m = 0.003;
  /// A rundown goes on through a pause up to this long, s (pulse tools, stick-slip: 0.3).
  double bridge_s = 0.4;
  double still_window_s = 0.3; ///< the balancer's travel is taken over this, s
  /// Held still: the gyro's slow mean (time constant rate_tau_s) below this, rad/s.
  double still_rate = 0.15;
  double rate_tau_s = 0.1;
  double still_travel_m = 0.004; ///< held still: travelled less than this over the window
  /// Farther than this from where the rundown started (balancer), the tool has left, m.
  double leave_travel_m = 0.012;
};

class RundownDetector {
public:
  explicit RundownDetector(const RundownDetectorParams& params = {})
      : params_(params) {}

  void reset();
  /// One balancer reading (fixed frame).
  void update_position(TimeNs t, const Eigen::Vector3d& p);
  /// One IMU sample: specific force (m/s²) and rate (rad/s) in a frame fixed to the
  /// tool. Returns active().
  bool update(TimeNs t, const Eigen::Vector3d& force, const Eigen::Vector3d& rate);

  bool active() const { return active_; }
  /// True for the one sample on which a rundown began.
  bool onset() const { return onset_; }
  /// True for the one sample on which a rundown ended.
  bool ended() const { return ended_; }
  /// The tool is still by the balancer (true before any reading: nothing says it moves).
  bool still() const { return still_; }
  int episodes() const { return episodes_; }
  /// The balancer reading when the current (or last) rundown began; false if none yet.
  bool start_point(Eigen::Vector3d& out) const {
    out = start_point_;
    return have_start_point_;
  }
  const RundownDetectorParams& params() const { return params_; }

private:
  static constexpr std::size_t kRing = 128;
  struct Reading {
    TimeNs t = 0;
    Eigen::Vector3d p{0, 0, 0};
  };
  double active_time(TimeNs now) const;

  RundownDetectorParams params_;
  bool have_force_ = false;
  TimeNs t_force_ = 0;
  Eigen::Vector3d mean_force_{0, 0, 0};
  Eigen::Vector3d mean_rate_{0, 0, 0};
  bool turning_ = false;
  std::array<TimeNs, kRing> vibrating_{}; ///< times of vibrating-and-still samples
  std::array<double, kRing> vibrating_dt_{};
  std::size_t vibrating_next_ = 0;
  std::size_t vibrating_count_ = 0;
  std::array<Reading, kRing> readings_{}; ///< balancer readings of the last still_window_s
  std::size_t readings_next_ = 0;
  std::size_t readings_count_ = 0;
  bool still_ = true;
  bool have_reading_ = false;
  Eigen::Vector3d last_reading_{0, 0, 0};
  bool active_ = false;
  bool onset_ = false;
  bool ended_ = false;
  TimeNs last_vibrating_ = 0;
  Eigen::Vector3d start_point_{0, 0, 0};
  bool have_start_point_ = false;
  bool candidate_ = false; ///< the evidence sufficed, being confirmed
  TimeNs candidate_t_ = 0;
  double candidate_vibrating_s_ = 0.0; ///< vibrating time of its evidence and since
  Eigen::Vector3d candidate_point_{0, 0, 0};
  int episodes_ = 0;
};

} // namespace fastrack::fusion
