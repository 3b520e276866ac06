#include <fastrack/teach/bolt_teacher.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace fastrack::teach {

BoltTeacher::BoltTeacher(TeachParams params, std::optional<Eigen::Vector3d> holder_tip)
    : params_(params)
    , holder_tip_(holder_tip) {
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

void BoltTeacher::restart(const TrackState& s) {
  open_ = true;
  start_ = s.t;
  last_t_ = s.t;
  n_ = 1;
  sum_ = to_eigen(s.tip);
  sum_sq_ = to_eigen(s.tip).squaredNorm();
  axis_sum_ = to_eigen(s.tool_axis);
}

std::optional<TaughtBolt> BoltTeacher::update(const TrackState& s) {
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
    restart(s);
    return std::nullopt;
  }
  const Eigen::Vector3d mean = sum_ / n_;
  if ((to_eigen(s.tip) - mean).norm() > params_.still_radius_m) {
    restart(s); // moved: a new window starts here
    return std::nullopt;
  }
  ++n_;
  sum_ += to_eigen(s.tip);
  sum_sq_ += to_eigen(s.tip).squaredNorm();
  axis_sum_ += to_eigen(s.tool_axis);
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
  armed_ = false;
  open_ = false;
  last_recorded_ = b.position;
  return b;
}

} // namespace fastrack::teach
