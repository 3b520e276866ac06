#include <fastrack/fusion/calibration/pivot_calibration.hpp>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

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

namespace {

struct LinearFit {
  Eigen::Vector3d tip_offset{0, 0, 0};
  Eigen::Vector3d pivot{0, 0, 0};
  double condition = 0.0;
};

// [R_i  -I] [t; c] = -p_i over samples [first, last), solved by SVD.
LinearFit fit_span(std::span<const Eigen::Vector3d> points,
                   std::span<const Eigen::Quaterniond> orientations, std::size_t first,
                   std::size_t last) {
  const std::size_t n = last - first;
  // Centred on the mean point so the condition number does not depend on where the
  // station's origin is (c is then solved relative to the mean).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = first; i < last; ++i) {
    mean += points[i];
  }
  mean /= static_cast<double>(n);
  Eigen::MatrixXd a(3 * n, 6);
  Eigen::VectorXd b(3 * n);
  for (std::size_t i = first; i < last; ++i) {
    const auto row = static_cast<Eigen::Index>(3 * (i - first));
    a.block<3, 3>(row, 0) = orientations[i].normalized().toRotationMatrix();
    a.block<3, 3>(row, 3) = -Eigen::Matrix3d::Identity();
    b.segment<3>(row) = -(points[i] - mean);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sigma = svd.singularValues();
  const double smallest = sigma(sigma.size() - 1);
  LinearFit fit;
  fit.condition = smallest > 0.0 ? sigma(0) / smallest : std::numeric_limits<double>::infinity();
  const Eigen::VectorXd x = svd.solve(b);
  fit.tip_offset = x.head<3>();
  fit.pivot = x.tail<3>() + mean;
  return fit;
}

double residual(const Eigen::Vector3d& point, const Eigen::Quaterniond& orientation,
                const LinearFit& fit) {
  return (point + orientation.normalized() * fit.tip_offset - fit.pivot).norm();
}

} // namespace

PivotResult pivot_calibration(std::span<const Eigen::Vector3d> points,
                              std::span<const Eigen::Quaterniond> orientations,
                              const PivotParams& params) {
  PivotResult r;
  const std::size_t n = std::min(points.size(), orientations.size());
  r.samples = static_cast<int>(n);
  const auto min_samples = static_cast<std::size_t>(std::max(params.min_samples, 3));
  if (n < min_samples) {
    r.verdict = PivotVerdict::TooFewSamples;
    return r;
  }
  // The span's ends: the tip settling into the cup and lifting out of it are not yet or
  // no longer a pivot, and their residuals grow steadily away from the fit. Samples are
  // dropped from either end while their residual is beyond what the rest of the span
  // shows (trim_residual_ratio times the median), and the fit repeats on what is left.
  // Only the ends: a tip that slid in mid-span is no pivot, and is refused below.
  std::size_t first = 0;
  std::size_t last = n;
  LinearFit fit = fit_span(points, orientations, first, last);
  const auto max_trim = static_cast<std::size_t>(params.max_trim_fraction * static_cast<double>(n));
  std::vector<double> norms;
  norms.reserve(n);
  for (int pass = 0; pass < params.max_trim_passes; ++pass) {
    norms.clear();
    for (std::size_t i = first; i < last; ++i) {
      norms.push_back(residual(points[i], orientations[i], fit));
    }
    std::vector<double> sorted = norms;
    std::nth_element(sorted.begin(),
                     sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double limit =
        std::max(params.trim_residual_ratio * sorted[sorted.size() / 2], params.trim_floor_m);
    std::size_t new_first = first;
    std::size_t new_last = last;
    while (new_first < new_last && norms[new_first - first] > limit) {
      ++new_first;
    }
    while (new_last > new_first && norms[new_last - 1 - first] > limit) {
      --new_last;
    }
    if ((new_first == first && new_last == last) || new_last - new_first < min_samples ||
        n - (new_last - new_first) > max_trim) {
      break;
    }
    first = new_first;
    last = new_last;
    fit = fit_span(points, orientations, first, last);
  }
  r.trimmed = static_cast<int>(n - (last - first));
  r.first = static_cast<int>(first);
  r.last = static_cast<int>(last);
  r.condition = fit.condition;
  r.tip_offset = fit.tip_offset;
  r.pivot = fit.pivot;
  const Eigen::Quaterniond reference = orientations[first].normalized();
  double sum = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    const double e = residual(points[i], orientations[i], fit);
    sum += e * e;
    r.max_residual_m = std::max(r.max_residual_m, e);
    r.rotation_deg =
        std::max(r.rotation_deg, reference.angularDistance(orientations[i].normalized()) * 180.0 /
                                     std::numbers::pi);
  }
  r.rms_residual_m = std::sqrt(sum / static_cast<double>(last - first));
  r.verdict = r.condition > params.max_condition             ? PivotVerdict::TooLittleRotation
              : r.rms_residual_m > params.max_rms_residual_m ? PivotVerdict::NotAPivot
                                                             : PivotVerdict::Ok;
  return r;
}

} // namespace fastrack::fusion
