#include <fastrack/teach/bolt_teacher.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace fastrack::teach {

BoltTeacher::BoltTeacher(TeachParams params, std::optional<Eigen::Vector3d> holder_tip)
    : params_(params)
    , holder_tip_(holder_tip)
    , heading_(params.heading) {
  if (!(params_.window_s >= 0.5)) {
    throw std::invalid_argument("teach: the still window must be at least 0.5 s");
  }
}

void BoltTeacher::rearm() {
  armed_ = true;
  open_ = false;
}

double BoltTeacher::still_s() const {
  return open_ ? static_cast<double>(last_t_ - start_) / 1e9 : 0.0;
}

namespace {

// q and -q are one rotation: sum each window's quaternions on the first one's side.
Eigen::Vector4d signed_coeffs(const Eigen::Quaterniond& q, const Eigen::Vector4d& reference) {
  const Eigen::Vector4d c = q.coeffs();
  return reference.dot(c) < 0.0 ? Eigen::Vector4d(-c) : c;
}

} // namespace

void BoltTeacher::restart(const TrackState& s, const Eigen::Vector3d* force) {
  open_ = true;
  start_ = s.t;
  last_t_ = s.t;
  n_ = 1;
  sum_ = to_eigen(s.tip);
  sum_sq_ = to_eigen(s.tip).squaredNorm();
  axis_sum_ = to_eigen(s.tool_axis);
  position_sum_ = to_eigen(s.position);
  orientation_sum_ = to_eigen(s.orientation).coeffs();
  force_sum_ = force != nullptr ? *force : Eigen::Vector3d::Zero();
  force_n_ = force != nullptr ? 1 : 0;
  rest_force_sum_.setZero();
  rest_orientation_sum_.setZero();
  rest_n_ = 0;
  add_rest(s, force);
  move_at_window_ = move_;
}

void BoltTeacher::add_rest(const TrackState& s, const Eigen::Vector3d* force) {
  // The window's second half: it opens while the tool may still settle (the tip within
  // still_radius_m of where it stops, the hand still braking).
  if (force == nullptr || static_cast<double>(s.t - start_) / 1e9 < 0.5 * params_.window_s) {
    return;
  }
  rest_force_sum_ += *force;
  rest_orientation_sum_ += rest_n_ == 0
                               ? to_eigen(s.orientation).coeffs()
                               : signed_coeffs(to_eigen(s.orientation), rest_orientation_sum_);
  ++rest_n_;
}

void BoltTeacher::balancer(const Eigen::Vector3d& point, TimeNs t) {
  have_balancer_ = true;
  heading_.add_position(move_, point, t);
}

void BoltTeacher::add_move(const TrackState& s, const Eigen::Vector3d* force) {
  const double dt = last_state_t_ != 0 ? static_cast<double>(s.t - last_state_t_) / 1e9 : 0.0;
  const Eigen::Quaterniond q = to_eigen(s.orientation);
  if (last_state_t_ != 0) {
    // The turn about the vertical since the last state: q = Rz(δψ)·q_last to first order.
    const Eigen::Quaterniond d = q * last_orientation_.conjugate();
    turned_rad_ += std::abs(2.0 * std::atan2(d.z(), d.w()));
  }
  last_state_t_ = s.t;
  last_orientation_ = q;
  if (force == nullptr || !have_balancer_) {
    return;
  }
  // Still, or held on the bolt through a rundown: no acceleration (the force then
  // carries only its noise and the motor's vibration, which the balancer does not see).
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  if (!s.stationary && !s.fastening) {
    // The tracked point's acceleration as the tracker sees it, R (f − offset) − g e_z.
    const Eigen::Vector3d offset =
        rest_offset_ ? *rest_offset_ : accel_offset().value_or(Eigen::Vector3d::Zero());
    acceleration = q * (*force - offset) - Eigen::Vector3d(0, 0, params_.gravity);
  }
  heading_.add_acceleration(move_, acceleration, s.t, dt);
}

void BoltTeacher::turn_heading(TaughtBolt& b) {
  // Predict: the walk since the last bolt (or the holder).
  constexpr double kRadPerDeg = std::numbers::pi / 180.0;
  const double walk = params_.heading_walk_deg_per_sqrt_s * kRadPerDeg;
  const double elapsed = heading_t_ != 0 ? static_cast<double>(b.t - heading_t_) / 1e9 : 0.0;
  heading_variance_ += std::pow(params_.gyro_scale_sigma * turned_rad_, 2) + walk * walk * elapsed;
  turned_rad_ = 0.0;
  heading_t_ = b.t;
  // Update with the move that ended at this hold (not the one from the holder).
  if (rest_offset_ && heading_.measures(move_at_window_)) {
    const double r = std::pow(params_.move_heading_sigma_deg * kRadPerDeg, 2);
    const double gain = heading_variance_ / (heading_variance_ + r);
    // Positive: the balancer's motion is turned anticlockwise from the tracked one, so
    // the true heading is the tracked one turned by it.
    heading_error_ += gain * (heading_.heading_error(move_at_window_) - heading_error_);
    heading_variance_ *= 1.0 - gain;
    heading_measured_ = true;
  }
  b.heading_sigma_deg = std::sqrt(heading_variance_) / kRadPerDeg;
  if (!heading_measured_) {
    return;
  }
  const Eigen::AngleAxisd turn(heading_error_, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d point = position_sum_ / n_;
  b.position = point + turn * (b.position - point);
  b.axis = (turn * b.axis).normalized();
  b.heading_from_balancer = true;
  b.heading_correction_deg = heading_error_ / kRadPerDeg;
}

std::optional<Eigen::Vector3d> BoltTeacher::accel_offset() const {
  if (offset_n_ == 0 ||
      static_cast<double>(seated_last_ - seated_since_) / 1e9 < params_.holder_rest_s) {
    return std::nullopt;
  }
  return Eigen::Vector3d(offset_sum_ / offset_n_);
}

void BoltTeacher::holder_rest(const TrackState& s, const Eigen::Vector3d* force) {
  // Seated, the tracker holds the holder's pose (valid or not yet: it starts there).
  const bool resting = force != nullptr && s.in_holder && s.stationary;
  if (!resting) {
    seated_ = false;
    return;
  }
  // In the holder the tracker holds the holder's pose: its heading is known again, and
  // the first move starts from here.
  fusion::HeadingConsistency::clear(move_);
  rest_offset_.reset();
  heading_error_ = 0.0;
  heading_variance_ = 0.0;
  heading_measured_ = false;
  turned_rad_ = 0.0;
  heading_t_ = s.t;
  if (!seated_) {
    // A new rest: it replaces the last one only once it has lasted holder_rest_s.
    const bool last_was_enough = accel_offset().has_value();
    if (!last_was_enough || s.t - seated_last_ > from_seconds(params_.holder_rest_s)) {
      seated_since_ = s.t;
      offset_sum_.setZero();
      offset_n_ = 0;
    }
    seated_ = true;
  }
  // At rest the accelerometer measures Rᵀ (0, 0, g) plus its offset.
  const Eigen::Vector3d gravity_tool =
      to_eigen(s.orientation).conjugate() * Eigen::Vector3d(0, 0, params_.gravity);
  offset_sum_ += *force - gravity_tool;
  ++offset_n_;
  seated_last_ = s.t;
}

void BoltTeacher::level(TaughtBolt& b) const {
  const std::optional<Eigen::Vector3d> offset = accel_offset();
  if (!offset || force_n_ != n_) {
    return;
  }
  const Eigen::Vector3d up_tool = force_sum_ / force_n_ - *offset;
  if (up_tool.norm() < 0.5 * params_.gravity) {
    return; // not gravity: no tilt to take from it
  }
  const Eigen::Quaterniond mean(Eigen::Vector4d(orientation_sum_.normalized()));
  // The smallest rotation (world frame, about a horizontal axis) that turns the
  // tracker's idea of the measured up onto the true up.
  const Eigen::Quaterniond level =
      Eigen::Quaterniond::FromTwoVectors(mean * up_tool.normalized(), Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d point = position_sum_ / n_;
  b.position = point + level * (b.position - point);
  b.axis = (level * b.axis).normalized();
  b.tilt_from_accelerometer = true;
  b.tilt_correction_deg = Eigen::AngleAxisd(level).angle() * 180.0 / std::numbers::pi;
}

std::optional<TaughtBolt> BoltTeacher::update(const TrackState& s) {
  return step(s, nullptr);
}

std::optional<TaughtBolt> BoltTeacher::update(const TrackState& s, const Eigen::Vector3d& force) {
  return step(s, &force);
}

std::optional<TaughtBolt> BoltTeacher::step(const TrackState& s, const Eigen::Vector3d* force) {
  holder_rest(s, force);
  add_move(s, force);
  if (!s.valid || s.fastening) {
    open_ = false;
    return std::nullopt;
  }
  if (!armed_) {
    if ((to_eigen(s.tip) - last_recorded_).norm() > params_.depart_m) {
      armed_ = true;
    } else {
      return std::nullopt;
    }
  }
  if (holder_tip_ && (to_eigen(s.tip) - *holder_tip_).norm() < params_.holder_radius_m) {
    open_ = false;
    return std::nullopt;
  }
  if (!open_) {
    restart(s, force);
    return std::nullopt;
  }
  const Eigen::Vector3d mean = sum_ / n_;
  if ((to_eigen(s.tip) - mean).norm() > params_.still_radius_m) {
    restart(s, force); // moved: a new window starts here
    return std::nullopt;
  }
  ++n_;
  sum_ += to_eigen(s.tip);
  sum_sq_ += to_eigen(s.tip).squaredNorm();
  axis_sum_ += to_eigen(s.tool_axis);
  position_sum_ += to_eigen(s.position);
  orientation_sum_ += signed_coeffs(to_eigen(s.orientation), orientation_sum_);
  if (force != nullptr) {
    force_sum_ += *force;
    ++force_n_;
  }
  add_rest(s, force);
  last_t_ = s.t;
  if (still_s() < params_.window_s) {
    return std::nullopt;
  }
  TaughtBolt b;
  b.position = sum_ / n_;
  b.axis = axis_sum_.normalized();
  // RMS distance from the mean: E|p|² - |E p|².
  b.spread_m = std::sqrt(std::max(0.0, sum_sq_ / n_ - b.position.squaredNorm()));
  // The axes' spread from the length of their mean (|mean of unit vectors| = cos θ for
  // small angles): θ_rms ≈ sqrt(2 (1 - |mean|)).
  const double r = std::min(1.0, axis_sum_.norm() / n_);
  b.axis_spread_deg = std::sqrt(2.0 * (1.0 - r)) * 180.0 / std::numbers::pi;
  b.window_s = still_s();
  b.samples = n_;
  b.t = s.t;
  level(b);
  turn_heading(b);
  if (rest_n_ > 0) {
    // The force's offset at this rest as the tracker sees it (its tilt error included),
    // over the window's second half: the next move's apparent acceleration starts from zero.
    const Eigen::Quaterniond rest(Eigen::Vector4d(rest_orientation_sum_.normalized()));
    rest_offset_ = Eigen::Vector3d(rest_force_sum_ / rest_n_ -
                                   rest.conjugate() * Eigen::Vector3d(0, 0, params_.gravity));
  }
  fusion::HeadingConsistency::clear(move_); // the next move starts here
  armed_ = false;
  open_ = false;
  last_recorded_ = b.position;
  return b;
}

} // namespace fastrack::teach
