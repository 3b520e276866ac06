// Option 1: IMU + magnetometer with the expert system of Ch. 4.
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/tracker_imu_mag.hpp>
#include <fastrack/fusion/trackers/tracker_imu_mag_tilt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace fastrack::fusion {
namespace {

std::size_t samples_in(double seconds_held, double rate_hz) {
  const double n = std::ceil(seconds_held * rate_hz);
  return n < 1.0 ? 1 : static_cast<std::size_t>(n);
}

ImuMagParams with_station(ImuMagParams p, const StationModel& s) {
  p.stationary.gravity = s.gravity;
  p.stationary.rate_hz = s.imu_rate_hz;
  p.fastening_mag.gravity = s.gravity;
  p.holder.gravity = s.gravity;
  return p;
}

} // namespace

double axis_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / std::numbers::pi;
}

ImuMagTracker::ImuMagTracker(const StationModel& station, const ImuMagParams& params)
    : station_(station)
    , params_(with_station(params, station))
    , stationary_(params_.stationary)
    , fastening_(params_.fastening)
    , fastening_mag_(params_.fastening_mag)
    , initial_rest_(InitialRestParams{params_.gyro_bias_s})
    , recent_accel_(samples_in(params_.departure_lookback_s, station.imu_rate_hz))
    , history_(samples_in(params_.fastening_rollback_s, station.imu_rate_hz) + 2) {
  HolderWatchParams seat;
  seat.tilt = params_.holder;
  seat.need_position = false; // no balancer: the tilt, stillness and seat time decide
  holder_ = HolderWatch(station_, seat);
  events_.reserve(16);
  reset(TrackerInit{});
}

void ImuMagTracker::reset(const TrackerInit& init) {
  init_ = init;
  state_ = {};
  stationary_.reset_state();
  fastening_.reset_state();
  fastening_mag_.reset_state();
  initial_rest_.reset_state();
  holder_.reset();
  recent_accel_.clear();
  history_.clear();
  events_.clear();
  out_ = {};
  if (init.mode == InitMode::Holder && station_.holder) {
    state_.q = station_.holder->orientation.normalized();
    state_.p = station_.holder->tip - state_.q * station_.tip_offset;
    state_.oriented = true;
  } else if (init.mode == InitMode::Known) {
    state_.q = init.orientation.normalized();
    state_.oriented = true;
  }
  if (init.position) {
    state_.p = *init.position;
  }
}

void ImuMagTracker::take_events(std::vector<BoltEvent>& out) {
  for (auto& e : events_) {
    out.push_back(std::move(e));
  }
  events_.clear();
}

void ImuMagTracker::zero_velocity(TimeNs t) {
  // (4-27): the velocity error grew from the last correction under a constant
  // acceleration error, so the position is off by half of V·Δt.
  const double span = seconds(t - state_.last_velocity_correction);
  state_.p -= state_.v * span / 2.0;
  state_.v.setZero();
  state_.last_velocity_correction = t;
}

void ImuMagTracker::identify_bolt(TimeNs t) {
  // (4-31): the tool z-axis (bit axis) within 15° of the bolt axis, then Rule 4-11: the least
  // tip error after the ZUPT.
  const Eigen::Vector3d axis = state_.q * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d tip = state_.p + state_.q * station_.tip_offset;
  BoltEvent event;
  event.t = t;
  event.fastening_index = state_.fastenings++;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t n = 0; n < station_.bolts.size(); ++n) {
    const BoltModel& b = station_.bolts[n];
    if (axis_angle_deg(axis, b.axis.normalized()) >= params_.axis_gate_deg) {
      continue;
    }
    const auto index = static_cast<BoltIndex>(n);
    event.candidates.push_back(index);
    const double err = (tip - b.position).norm();
    if (err < best) {
      best = err;
      event.bolt = index;
    }
  }
  if (event.bolt != kNoBolt) {
    const BoltModel& b = station_.bolts[static_cast<std::size_t>(event.bolt)];
    // Confidence falls with the tip error the IMU had accumulated (choice: 50 mm → 0.5).
    event.confidence = 1.0 / (1.0 + best / 0.05);
    // (4-33): the tip is on the bolt, so the IMU position follows from it.
    state_.p = b.position - state_.q * station_.tip_offset;
    state_.last_position_reset = t;
  }
  events_.push_back(std::move(event));
}

void ImuMagTracker::update_imu(const ImuSample& sample) {
  const TimeNs t = sample.t;
  double dt = state_.started ? seconds(t - state_.t_last) : 0.0;
  if (dt < 0.0 || dt > params_.max_dt_s) {
    dt = 0.0; // out of order or a gap: do not integrate across it
  }
  if (!state_.started) {
    state_.started = true;
    state_.last_velocity_correction = t;
    state_.last_position_reset = t;
  }
  state_.t_last = t;

  const Eigen::Vector3d accel = station_.imu_to_tool * to_eigen(sample.accel);
  Eigen::Vector3d omega = station_.imu_to_tool * to_eigen(sample.gyro);
  if (params_.gyro_bias_s > 0.0) {
    // Rules 6-1..6-3: ω = 0 during the rest, then the bias removed.
    omega = initial_rest_.rate_after(t, omega, accel);
  }
  if (!state_.oriented) {
    state_.q = tilt_and_yaw(accel, 0.0); // Unknown: tilt now, heading unknown (0)
    state_.oriented = true;
  }

  const bool stationary = stationary_.update(t, accel, omega);
  const bool with_mag = params_.use_magnetometer && sample.has_mag;
  const bool fastening = with_mag ? fastening_mag_.update(t, accel, to_eigen(sample.mag))
                                  : fastening_.update(t, accel);
  const bool onset = with_mag ? fastening_mag_.onset() : fastening_.onset();
  const bool still = stationary || fastening;
  recent_accel_.push(accel);
  if (onset) {
    // Roll back to before the first peak of the detecting window (choice, see Params).
    const TimeNs back = t - from_seconds(params_.fastening_rollback_s);
    for (std::size_t i = history_.size(); i-- > 0;) {
      if (history_[i].t <= back || i == 0) {
        state_.p = history_[i].p;
        state_.v = history_[i].v;
        break;
      }
    }
    state_.was_still = false; // the ZUPT below starts from the rolled-back V
  }

  // Orientation: ω ← 0 at rest and while the bit holds the tool on a bolt (Rule 4-2).
  if (!still) {
    state_.q = integrate_body_rate(state_.q, omega, dt);
  }
  if (stationary) {
    state_.rest_accel = stationary_.mean_accel();
    state_.q = correct_tilt(state_.q, state_.rest_accel); // (4-23..4-26)
  }

  // Velocity and position: strapdown v̇ = C·a − g, ṗ = v; ZUPT on entering rest.
  if (still) {
    if (!state_.was_still) {
      zero_velocity(t);
    }
    state_.v.setZero();
    state_.last_velocity_correction = t;
  } else {
    if (state_.was_stationary) {
      // Leaving rest: the start of the motion was below Rule 4-1's noise level for a while.
      const Eigen::Vector3d& rest = state_.rest_accel;
      for (std::size_t i = 0; i + 1 < recent_accel_.size(); ++i) {
        state_.v += state_.q * (recent_accel_[i] - rest) / station_.imu_rate_hz;
      }
    }
    const Eigen::Vector3d v_old = state_.v;
    state_.v += (state_.q * accel - Eigen::Vector3d(0, 0, station_.gravity)) * dt;
    state_.p += 0.5 * (v_old + state_.v) * dt;
  }
  state_.was_still = still;
  state_.was_stationary = stationary;
  history_.push({t, state_.p, state_.v});

  HolderInputs seat;
  seat.t = t;
  seat.stationary = stationary;
  seat.mean_force = stationary_.mean_accel();
  seat.force = accel;
  seat.rate = omega;
  seat.orientation = state_.q;
  if (holder_.update(seat)) { // Rule 4-3 (holder): pose known up to φ, recovered from Ā
    state_.q = holder_.pose().orientation;
    state_.p = holder_.pose().position;
    state_.last_position_reset = t;
  }
  const bool in_holder = holder_.seated();
  if (onset) {
    identify_bolt(t);
  }
  publish(t, stationary, fastening, in_holder);
}

void ImuMagTracker::publish(TimeNs t, bool stationary, bool fastening, bool in_holder) {
  out_.t = t;
  set_pose(out_, state_.q, state_.p, station_.tip_offset);
  const double tau = seconds(t - state_.last_position_reset);
  out_.tip_sigma = 0.5 * params_.accel_error * tau * tau;
  out_.stationary = stationary;
  out_.fastening = fastening;
  out_.in_holder = in_holder;
  out_.valid = state_.oriented;
}

std::unique_ptr<Tracker> make_imu_mag_tracker(const StationModel& station,
                                              const TrackerOptions& options) {
  ImuMagParams params;
  params.use_magnetometer = options.use_magnetometer;
  return std::make_unique<ImuMagTracker>(station, params);
}

} // namespace fastrack::fusion
