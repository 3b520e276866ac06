#include <fastrack/fusion/calibration/pivot_calibration.hpp>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace fastrack::fusion {

const char* to_string(PivotVerdict v) {
  switch (v) {
  case PivotVerdict::Ok:
    return "ok";
  case PivotVerdict::TooFewSamples:
    return "too few samples";
  case PivotVerdict::TooLittleRotation:
    return "too little rotation";
  case PivotVerdict::NotAPivot:
    return "not a pivot (the tip moved)";
  }
  return "?";
}

PivotResult pivot_calibration(std::span<const Eigen::Vector3d> points,
                              std::span<const Eigen::Quaterniond> orientations,
                              const PivotParams& params) {
  PivotResult r;
  const std::size_t n = std::min(points.size(), orientations.size());
  r.samples = static_cast<int>(n);
  if (r.samples < std::max(params.min_samples, 3)) {
    r.verdict = PivotVerdict::TooFewSamples;
    return r;
  }
  // Centred on the mean point so the condition number does not depend on where the
  // station's origin is (c is then solved relative to the mean).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mean += points[i];
  }
  mean /= static_cast<double>(n);
  Eigen::MatrixXd a(3 * n, 6);
  Eigen::VectorXd b(3 * n);
  const Eigen::Quaterniond first = orientations[0].normalized();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Quaterniond q = orientations[i].normalized();
    const auto row = static_cast<Eigen::Index>(3 * i);
    a.block<3, 3>(row, 0) = q.toRotationMatrix();
    a.block<3, 3>(row, 3) = -Eigen::Matrix3d::Identity();
    b.segment<3>(row) = -(points[i] - mean);
    r.rotation_deg = std::max(r.rotation_deg, first.angularDistance(q) * 180.0 / std::numbers::pi);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sigma = svd.singularValues();
  const double smallest = sigma(sigma.size() - 1);
  r.condition = smallest > 0.0 ? sigma(0) / smallest : std::numeric_limits<double>::infinity();
  const Eigen::VectorXd x = svd.solve(b);
  r.tip_offset = x.head<3>();
  r.pivot = x.tail<3>() + mean;
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = (points[i] + orientations[i].normalized() * r.tip_offset - r.pivot).norm();
    sum += e * e;
    r.max_residual_m = std::max(r.max_residual_m, e);
  }
  r.rms_residual_m = std::sqrt(sum / static_cast<double>(n));
  r.verdict = r.condition > params.max_condition             ? PivotVerdict::TooLittleRotation
              : r.rms_residual_m > params.max_rms_residual_m ? PivotVerdict::NotAPivot
                                                             : PivotVerdict::Ok;
  return r;
}

} // namespace fastrack::fusion
