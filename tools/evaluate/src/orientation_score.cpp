// OrientationScore (orientation_score.hpp).
#include <fastrack/core/units.hpp>
#include <fastrack/evaluate/orientation_score.hpp>
#include <fastrack/fusion/quaternion.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fastrack::evaluate {

void OrientationScore::add(const Eigen::Quaterniond& estimate, const Eigen::Quaterniond& truth) {
  const fusion::OrientationError e = fusion::orientation_error(estimate, truth);
  ++n_;
  sum_total_ += e.total * e.total;
  sum_heading_ += e.heading * e.heading;
  sum_inclination_ += e.inclination * e.inclination;
  max_total_ = std::max(max_total_, e.total);
  max_heading_ = std::max(max_heading_, e.heading);
  max_inclination_ = std::max(max_inclination_, e.inclination);
}

ErrorStats OrientationScore::stats(double sum_sq, double max) const {
  ErrorStats s;
  if (n_ > 0) {
    s.rmse_deg = kDegPerRad * std::sqrt(sum_sq / static_cast<double>(n_));
    s.max_deg = kDegPerRad * max;
  }
  return s;
}

} // namespace fastrack::evaluate
