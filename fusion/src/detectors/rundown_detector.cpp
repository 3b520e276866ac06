// A rundown from vibration while the tool is held still (rundown_detector.hpp).
#include <fastrack/fusion/detectors/rundown_detector.hpp>

#include <algorithm>
#include <cmath>

namespace fastrack::fusion {

void RundownDetector::reset() {
  *this = RundownDetector(params_);
}

void RundownDetector::update_position(TimeNs t, const Eigen::Vector3d& p) {
  readings_[readings_next_] = Reading{t, p};
  readings_next_ = (readings_next_ + 1) % kRing;
  readings_count_ = std::min(readings_count_ + 1, kRing);
  have_reading_ = true;
  last_reading_ = p;
  // Held still: every reading of the last still_window_s within still_travel_m of this one.
  const TimeNs from = t - from_seconds(params_.still_window_s);
  double travel = 0.0;
  for (std::size_t k = 0; k < readings_count_; ++k) {
    const Reading& r = readings_[(readings_next_ + kRing - 1 - k) % kRing];
    if (r.t < from) {
      break;
    }
    travel = std::max(travel, (r.p - p).norm());
  }
  still_ = travel < params_.still_travel_m;
  if (candidate_ && (p - candidate_point_).norm() > params_.confirm_travel_m) {
    still_ = false; // the evidence was the hand's acceleration: the tool moves
  }
  if (!still_) {
    // Moving: what vibrated so far was not a rundown's; a rundown's evidence starts afresh.
    candidate_ = false;
    vibrating_count_ = 0;
  }
}

double RundownDetector::active_time(TimeNs now) const {
  const TimeNs from = now - from_seconds(params_.evidence_window_s);
  double sum = 0.0;
  for (std::size_t k = 0; k < vibrating_count_; ++k) {
    const std::size_t i = (vibrating_next_ + kRing - 1 - k) % kRing;
    if (vibrating_[i] <= from) {
      break;
    }
    sum += vibrating_dt_[i];
  }
  return sum;
}

bool RundownDetector::update(TimeNs t, const Eigen::Vector3d& force, const Eigen::Vector3d& rate) {
  onset_ = false;
  ended_ = false;
  if (!have_force_) {
    have_force_ = true;
    t_force_ = t;
    mean_force_ = force;
    return active_;
  }
  // Sample spacing, at most 0.1 s (a longer gap is a dropout: it counts as one sample's).
  const double dt = std::clamp(seconds(t - t_force_), 0.0, 0.1);
  t_force_ = t;
  // A still tool's specific force (gravity) turns in its frame against the tool's turn:
  // f ← f − ω×f·dt keeps the reference on it.
  mean_force_ -= rate.cross(mean_force_) * dt;
  const bool vibrating = (force - mean_force_).norm() > params_.active_accel;
  // The slow means: first order, time constants reference_tau_s and rate_tau_s.
  const double alpha = 1.0 - std::exp(-dt / std::max(params_.reference_tau_s, 1e-3));
  // Each step clipped to active_accel: a knock's impulse (tens of m/s² for a sample or
  // two) moves the mean by at most alpha·active_accel, so it leaves no offset behind
  // that would read as vibration for the next half second.
  const Eigen::Vector3d step = force - mean_force_;
  const double size = step.norm();
  mean_force_ += alpha * (size > params_.active_accel ? params_.active_accel / size : 1.0) * step;
  const double beta = 1.0 - std::exp(-dt / std::max(params_.rate_tau_s, 1e-3));
  mean_rate_ += beta * (rate - mean_rate_);
  const bool turning = mean_rate_.norm() > params_.still_rate;
  if (turning) {
    // Turned by the hand: not held on a bolt; the evidence so far was not a rundown's.
    candidate_ = false;
    vibrating_count_ = 0;
  }
  turning_ = turning;
  if (!still_ || turning) {
    // Moving or turning: the reference follows the force itself, so the tool comes to
    // rest against its own still force, not against a mean that still holds the move.
    mean_force_ = force;
  }

  if (vibrating && still_ && !turning) {
    vibrating_[vibrating_next_] = t;
    vibrating_dt_[vibrating_next_] = dt;
    vibrating_next_ = (vibrating_next_ + 1) % kRing;
    vibrating_count_ = std::min(vibrating_count_ + 1, kRing);
    last_vibrating_ = t;
    if (candidate_) {
      candidate_vibrating_s_ += dt;
    }
  }
  if (!active_) {
    if (!candidate_ && vibrating && still_ && !turning &&
        active_time(t) >= params_.onset_active_s) {
      candidate_ = true;
      candidate_t_ = t;
      candidate_vibrating_s_ = active_time(t);
      candidate_point_ = last_reading_;
    }
    if (candidate_ && seconds(t - last_vibrating_) > params_.bridge_s) {
      candidate_ = false; // the vibration stopped before it was confirmed
    }
    // Confirmed: the tool stayed put for confirm_s, and it vibrated for longer than two
    // knocks ring (the evidence's and the confirmation's samples; half a sample's margin,
    // as the sums are of sample spacings), so that two knocks are no rundown. It need not
    // vibrate at this very sample: a 0.3 s rundown of a pulse tool at 1 m/s² RMS has
    // its evidence only at its last impulses, and a rundown that ended while it was
    // confirmed, the tool still on the bolt, is a rundown all the same.
    if (candidate_ && still_ && !turning && seconds(t - candidate_t_) >= params_.confirm_s &&
        candidate_vibrating_s_ > 2.0 * params_.knock_ring_s + 0.5 * dt) {
      candidate_ = false;
      active_ = true;
      onset_ = true;
      ++episodes_;
      have_start_point_ = have_reading_;
      start_point_ = last_reading_;
    }
    return active_;
  }
  const bool quiet = seconds(t - last_vibrating_) > params_.bridge_s;
  const bool left = have_start_point_ && have_reading_ &&
                    (last_reading_ - start_point_).norm() > params_.leave_travel_m;
  if (quiet || left) {
    active_ = false;
    ended_ = true;
    // What vibrated before the end belongs to this rundown, not to the next one's onset.
    vibrating_count_ = 0;
  }
  return active_;
}

} // namespace fastrack::fusion
