// The rest at start-up (Rules 6-1..6-3): while the tool rests, sum the gyro's
// rate and the specific force; the mean rate is the gyro's bias (Rule 6-2),
// subtracted from every later rate (Rule 6-3), and the mean force gives the
// tilt the tracking starts from. Every tracker takes its start-up bias here.
//
// The rest lasts `duration_s` (the thesis: 1 s). With `extend_over_rest` it goes
// on for as long as the tool keeps resting, so a longer rest gives a better
// bias; the caller says when the tool has moved. Samples the caller marks as
// disturbed (a knock on the case and its ringing) stay out of the sums.
#pragma once

#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

namespace fastrack::fusion {

struct InitialRestParams {
  double duration_s = 1.0;       ///< Rule 6-1: at least this long, s
  bool extend_over_rest = false; ///< go on until the caller reports motion
};

struct InitialRestState {
  bool started = false;
  TimeNs t_start = 0;
  bool done = false;                  ///< the rest is over: bias() is final
  Eigen::Vector3d gyro_sum{0, 0, 0};  ///< Σ ω_meas (Rule 6-1)
  Eigen::Vector3d force_sum{0, 0, 0}; ///< Σ specific force
  long samples = 0;
  Eigen::Vector3d bias{0, 0, 0}; ///< Rule 6-2, rad/s (the running mean until done)
};

class InitialRestEstimator {
public:
  explicit InitialRestEstimator(const InitialRestParams& params = {})
      : params_(params) {}

  /// One sample (rate rad/s, force m/s², both in one body frame). `disturbed`:
  /// leave it out of the sums. `moved`: the tool has moved, which ends an
  /// extended rest once duration_s has passed. Returns true while the rest
  /// goes on (the tracker outputs ω = 0 and does not track yet).
  bool update(TimeNs t, const Eigen::Vector3d& rate, const Eigen::Vector3d& force,
              bool disturbed = false, bool moved = false);

  bool done() const { return state_.done; }
  /// The bias: the mean rate of the rest so far (final once done()), rad/s.
  const Eigen::Vector3d& bias() const { return state_.bias; }
  /// The mean specific force of the rest, m/s² (zero before the first sample).
  Eigen::Vector3d mean_force() const;
  /// Rule 6-3: the rate with the bias removed.
  Eigen::Vector3d corrected(const Eigen::Vector3d& rate) const { return rate - state_.bias; }
  /// update(), then the rate a tracker integrates: zero while the rest goes on
  /// (Rule 6-1), corrected() once it is over.
  Eigen::Vector3d rate_after(TimeNs t, const Eigen::Vector3d& rate, const Eigen::Vector3d& force) {
    return update(t, rate, force) ? Eigen::Vector3d::Zero() : corrected(rate);
  }

  const InitialRestParams& params() const { return params_; }
  const InitialRestState& state() const { return state_; }
  void set_state(const InitialRestState& state) { state_ = state; }
  void reset_state() { state_ = {}; }

private:
  InitialRestParams params_;
  InitialRestState state_;
};

} // namespace fastrack::fusion
