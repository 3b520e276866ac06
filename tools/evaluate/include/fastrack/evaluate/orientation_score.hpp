// BROAD's orientation error measures accumulated over scored samples
// (Laidig et al., "BROAD", Data 6(7):72, 2021): total, heading, inclination.
#pragma once

#include <Eigen/Geometry>

namespace fastrack::evaluate {

struct ErrorStats {
  double rmse_deg = 0.0;
  double max_deg = 0.0;
};

class OrientationScore {
public:
  void add(const Eigen::Quaterniond& estimate, const Eigen::Quaterniond& truth);
  long samples() const { return n_; }
  ErrorStats total() const { return stats(sum_total_, max_total_); }
  ErrorStats heading() const { return stats(sum_heading_, max_heading_); }
  ErrorStats inclination() const { return stats(sum_inclination_, max_inclination_); }

private:
  ErrorStats stats(double sum_sq, double max) const;
  long n_ = 0;
  double sum_total_ = 0.0;
  double sum_heading_ = 0.0;
  double sum_inclination_ = 0.0;
  double max_total_ = 0.0;
  double max_heading_ = 0.0;
  double max_inclination_ = 0.0;
};

} // namespace fastrack::evaluate
