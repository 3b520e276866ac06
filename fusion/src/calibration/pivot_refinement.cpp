#include <fastrack/fusion/calibration/pivot_refinement.hpp>
#include <fastrack/fusion/quaternion.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fastrack::fusion {

void PivotMotion::clear() {
  rate_t.clear();
  rates.clear();
  point_t.clear();
  points.clear();
  start = Eigen::Quaterniond::Identity();
}

namespace {

// The unknowns, in one vector: the motion's (the Jacobian by differences), then the
// cup's reading at each knot (the Jacobian exact: the readings are linear in them).
enum Block : int {
  kTurn = 0,     ///< δθ: the tracker's start turned by exp(δθ), fixed frame, rad
  kGyroBias = 3, ///< rad/s
  kGyroGain = 6, ///< 1
  kTip = 9,      ///< m
  kKnots = 12,   ///< m, three per knot
};
// The step of the differences, per block, in the block's units: small against what the
// fit resolves, large against rounding.
constexpr double kDifferenceStep[4] = {1e-6, 1e-7, 1e-6, 1e-7};

Eigen::Vector3d block(const Eigen::VectorXd& x, int b) {
  return x.segment<3>(b);
}

// The readings the IMU's samples cover, in time order, and those samples.
struct PivotData {
  PivotMotion motion;
};

PivotData usable(const PivotMotion& motion) {
  PivotData d;
  d.motion.start = motion.start.normalized();
  const std::size_t n_rates = std::min(motion.rate_t.size(), motion.rates.size());
  if (n_rates < 2) {
    return d;
  }
  const auto n = static_cast<long>(n_rates);
  d.motion.rate_t.assign(motion.rate_t.begin(), motion.rate_t.begin() + n);
  d.motion.rates.assign(motion.rates.begin(), motion.rates.begin() + n);
  const std::size_t n_points = std::min(motion.point_t.size(), motion.points.size());
  for (std::size_t i = 0; i < n_points; ++i) {
    const double t = motion.point_t[i];
    if (t >= d.motion.rate_t.front() && t <= d.motion.rate_t.back() &&
        (d.motion.point_t.empty() || t > d.motion.point_t.back())) {
      d.motion.point_t.push_back(t);
      d.motion.points.push_back(motion.points[i]);
    }
  }
  return d;
}

// The orientation the unknowns give at every IMU sample and every reading: the start
// turned by δθ, then the gyro (bias and gain corrected) integrated, the rate over a
// step the mean of its ends' (a reading inside a step takes the rate interpolated to
// the middle of its part).
struct Orientations {
  std::vector<Eigen::Quaterniond> at_samples;
  std::vector<Eigen::Quaterniond> at_readings;
};

void orient(const PivotData& d, const Eigen::VectorXd& x, Orientations& o) {
  const PivotMotion& m = d.motion;
  const Eigen::Vector3d bias = block(x, kGyroBias);
  const Eigen::Vector3d gain = Eigen::Vector3d::Ones() + block(x, kGyroGain);
  const auto rate = [&](std::size_t k) { return (m.rates[k] - bias).cwiseProduct(gain); };
  o.at_samples.resize(m.rate_t.size());
  o.at_readings.resize(m.point_t.size());
  Eigen::Quaterniond q = rotation_vector_to_quaternion(block(x, kTurn)) * m.start;
  o.at_samples[0] = q;
  for (std::size_t k = 0; k + 1 < m.rate_t.size(); ++k) {
    q = integrate_body_rate(q, 0.5 * (rate(k) + rate(k + 1)), m.rate_t[k + 1] - m.rate_t[k]);
    o.at_samples[k + 1] = q;
  }
  std::size_t k = 0;
  for (std::size_t j = 0; j < m.point_t.size(); ++j) {
    const double tp = m.point_t[j];
    while (k + 2 < m.rate_t.size() && m.rate_t[k + 1] <= tp) {
      ++k;
    }
    const double dt = tp - m.rate_t[k];
    const double frac = dt / (m.rate_t[k + 1] - m.rate_t[k]);
    o.at_readings[j] =
        integrate_body_rate(o.at_samples[k], rate(k) + 0.5 * frac * (rate(k + 1) - rate(k)), dt);
  }
}

// What is fitted: readings [lo, hi), and the knots of the cup's reading: evenly over
// the readings' time, at most knot_s apart; between two knots it is interpolated.
struct Span {
  std::size_t lo = 0;
  std::size_t hi = 0;
  double t0 = 0.0;
  double knot_spacing_s = 1.0;
  int knots = 1;

  /// Knot `left` and the weight of the one after it, at time t.
  std::pair<int, double> knot_at(double t) const {
    if (knots == 1) {
      return {0, 0.0};
    }
    const double u = std::clamp((t - t0) / knot_spacing_s, 0.0, static_cast<double>(knots - 1));
    const int left = std::min(static_cast<int>(u), knots - 2);
    return {left, u - left};
  }
  double knot_time(int i) const { return t0 + i * knot_spacing_s; }
};

Span make_span(const PivotData& d, std::size_t lo, std::size_t hi, double knot_s) {
  Span s;
  s.lo = lo;
  s.hi = hi;
  const double t_lo = d.motion.point_t[lo];
  const double t_hi = d.motion.point_t[hi - 1];
  const double length = t_hi - t_lo;
  s.t0 = t_lo;
  s.knots = 1 + static_cast<int>(std::ceil(length / knot_s - 1e-9));
  s.knots = std::max(s.knots, 2);
  s.knot_spacing_s = length > 0.0 ? length / (s.knots - 1) : 1.0;
  return s;
}

Eigen::Vector3d cup_at(const Span& s, const Eigen::VectorXd& x, double t) {
  const auto [left, w] = s.knot_at(t);
  const Eigen::Vector3d a = x.segment<3>(kKnots + 3 * left);
  return left + 1 < s.knots
             ? Eigen::Vector3d((1.0 - w) * a + w * x.segment<3>(kKnots + 3 * left + 3))
             : a;
}

// Priors: gyro bias and gain; the knots' rate and its change.
std::size_t prior_rows(const Span& s) {
  return 6 + 3 * static_cast<std::size_t>(s.knots - 1) +
         3 * static_cast<std::size_t>(std::max(s.knots - 2, 0));
}
// The knots' priors, per knot interval: the drift's step (its rate over the interval)
// and the step's change (the rate's change over it).
double knot_step_sigma(const PivotRefineParams& refine, const Span& s) {
  return refine.drift_sigma_ms * s.knot_spacing_s;
}
double knot_change_sigma(const PivotRefineParams& refine, const Span& s) {
  return refine.drift_accel_sigma_ms2 * s.knot_spacing_s * s.knot_spacing_s;
}

std::size_t residual_count(const Span& s) {
  return 3 * (s.hi - s.lo) + prior_rows(s);
}

// The residuals, each divided by its σ: the readings, then the priors.
void residuals(const PivotData& d, const Span& s, const Eigen::VectorXd& x,
               const PivotRefineParams& refine, Orientations& o, Eigen::VectorXd& r) {
  const PivotMotion& m = d.motion;
  orient(d, x, o);
  const Eigen::Vector3d tip = block(x, kTip);
  r.resize(static_cast<Eigen::Index>(residual_count(s)));
  Eigen::Index row = 0;
  for (std::size_t j = s.lo; j < s.hi; ++j, row += 3) {
    r.segment<3>(row) =
        (m.points[j] + o.at_readings[j] * tip - cup_at(s, x, m.point_t[j])) / refine.point_sigma_m;
  }
  r.segment<3>(row) = block(x, kGyroBias) / refine.gyro_bias_sigma_rad_s;
  r.segment<3>(row + 3) = block(x, kGyroGain) / refine.gyro_gain_sigma;
  row += 6;
  // The reading's drift as the balancer's slow error moves: its rate within its spread
  // (drift_sigma_ms), and its rate's change between knots within drift_accel_sigma_ms2.
  const double rate_sigma = knot_step_sigma(refine, s);
  const double change_sigma = knot_change_sigma(refine, s);
  for (int i = 0; i + 1 < s.knots; ++i, row += 3) {
    r.segment<3>(row) =
        (x.segment<3>(kKnots + 3 * i + 3) - x.segment<3>(kKnots + 3 * i)) / rate_sigma;
  }
  for (int i = 0; i + 2 < s.knots; ++i, row += 3) {
    r.segment<3>(row) = (x.segment<3>(kKnots + 3 * i + 6) - 2.0 * x.segment<3>(kKnots + 3 * i + 3) +
                         x.segment<3>(kKnots + 3 * i)) /
                        change_sigma;
  }
}

// Gauss–Newton over the span; returns the iterations taken.
int gauss_newton(const PivotData& d, const Span& s, const PivotRefineParams& refine,
                 Eigen::VectorXd& x) {
  Orientations o;
  Eigen::VectorXd r;
  Eigen::VectorXd shifted;
  const auto rows = static_cast<Eigen::Index>(residual_count(s));
  const auto unknowns = static_cast<Eigen::Index>(x.size());
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(rows, unknowns);
  // The knots' columns do not change: the readings and the priors are linear in them.
  Eigen::Index row = 0;
  for (std::size_t i = s.lo; i < s.hi; ++i, row += 3) {
    const auto [left, w] = s.knot_at(d.motion.point_t[i]);
    for (int a = 0; a < 3; ++a) {
      j(row + a, kKnots + 3 * left + a) = -(1.0 - w) / refine.point_sigma_m;
      if (left + 1 < s.knots) {
        j(row + a, kKnots + 3 * left + 3 + a) = -w / refine.point_sigma_m;
      }
    }
  }
  row += 6;
  const double rate_sigma = knot_step_sigma(refine, s);
  const double change_sigma = knot_change_sigma(refine, s);
  for (int i = 0; i + 1 < s.knots; ++i, row += 3) {
    for (int a = 0; a < 3; ++a) {
      j(row + a, kKnots + 3 * i + a) = -1.0 / rate_sigma;
      j(row + a, kKnots + 3 * i + 3 + a) = 1.0 / rate_sigma;
    }
  }
  for (int i = 0; i + 2 < s.knots; ++i, row += 3) {
    for (int a = 0; a < 3; ++a) {
      j(row + a, kKnots + 3 * i + a) = 1.0 / change_sigma;
      j(row + a, kKnots + 3 * i + 3 + a) = -2.0 / change_sigma;
      j(row + a, kKnots + 3 * i + 6 + a) = 1.0 / change_sigma;
    }
  }
  int iterations = 0;
  while (iterations < refine.max_iterations) {
    residuals(d, s, x, refine, o, r);
    // The motion's columns by differences (each evaluation integrates the span once).
    for (int c = 0; c < kKnots; ++c) {
      const double h = kDifferenceStep[c / 3];
      Eigen::VectorXd moved = x;
      moved(c) += h;
      residuals(d, s, moved, refine, o, shifted);
      j.col(c) = (shifted - r) / h;
    }
    const Eigen::VectorXd step = -(j.transpose() * j).ldlt().solve(j.transpose() * r);
    if (!step.allFinite()) {
      break;
    }
    x += step;
    ++iterations;
    if (step.segment<3>(kTip).norm() < refine.step_m) {
      break;
    }
  }
  return iterations;
}

// The unknowns on a new span: the motion's kept, the knots laid anew along the old
// reading of the cup.
Eigen::VectorXd relaid(const Eigen::VectorXd& x, const Span& from, const Span& to) {
  Eigen::VectorXd y(kKnots + 3 * to.knots);
  y.head<kKnots>() = x.head<kKnots>();
  for (int i = 0; i < to.knots; ++i) {
    y.segment<3>(kKnots + 3 * i) = cup_at(from, x, to.knot_time(i));
  }
  return y;
}

} // namespace

PivotRefinement refine_pivot(const PivotMotion& motion, const PivotParams& params,
                             const PivotRefineParams& refine) {
  PivotRefinement out;
  const PivotData d = usable(motion);
  const std::vector<Eigen::Vector3d>& points = d.motion.points;
  const std::size_t n = points.size();
  Orientations o;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(kKnots);
  if (n > 0) {
    orient(d, x, o);
  }
  // The first fit, on the tracker's start and the gyro as read, gives the initial t and
  // the cup. It also trims the span's ends (the tip settling into the cup and lifting
  // out). Each refinement shrinks the residuals, so the ends are trimmed again on the
  // refined motion, and refined again, until what is kept stays the same.
  const PivotResult first = pivot_calibration(points, o.at_readings, params);
  if (first.verdict == PivotVerdict::TooFewSamples ||
      first.verdict == PivotVerdict::TooLittleRotation) {
    out.fit = first;
    return out;
  }
  auto lo = static_cast<std::size_t>(first.first);
  auto hi = static_cast<std::size_t>(first.last);
  Span s = make_span(d, lo, hi, refine.drift_knot_s);
  x = Eigen::VectorXd::Zero(kKnots + 3 * s.knots);
  x.segment<3>(kTip) = first.tip_offset;
  for (int i = 0; i < s.knots; ++i) {
    x.segment<3>(kKnots + 3 * i) = first.pivot;
  }
  const double trim_allowed = params.max_trim_fraction * static_cast<double>(n);
  // The readings as if the cup's reading had stayed where it is at the span's middle.
  const double middle_s = 0.5 * (d.motion.point_t[lo] + d.motion.point_t[hi - 1]);
  std::vector<Eigen::Vector3d> steady(n);
  const auto steady_points = [&](double at) {
    const Eigen::Vector3d reference = cup_at(s, x, at);
    for (std::size_t i = 0; i < n; ++i) {
      steady[i] = points[i] - (cup_at(s, x, d.motion.point_t[i]) - reference);
    }
  };
  for (int round = 0; round < refine.max_rounds; ++round) {
    out.iterations += gauss_newton(d, s, refine, x);
    orient(d, x, o);
    steady_points(middle_s);
    PivotParams again = params;
    again.max_trim_fraction =
        (trim_allowed - static_cast<double>(n - (hi - lo))) / static_cast<double>(hi - lo);
    const PivotResult kept =
        pivot_calibration(std::span(steady).subspan(lo, hi - lo),
                          std::span(o.at_readings).subspan(lo, hi - lo), again);
    if (kept.trimmed == 0) {
      break;
    }
    hi = lo + static_cast<std::size_t>(kept.last);
    lo += static_cast<std::size_t>(kept.first);
    const Span next = make_span(d, lo, hi, refine.drift_knot_s);
    x = relaid(x, s, next);
    s = next;
  }
  // The condition, the turn and the verdict, as pivot_calibration() gives them, on the
  // refined orientations and the readings without the drift; the tip offset and its
  // residuals are the fit's own, the pivot the cup's reading at the span's middle.
  const double mid = 0.5 * (d.motion.point_t[lo] + d.motion.point_t[hi - 1]);
  PivotParams final_params = params;
  final_params.max_trim_fraction = 0.0;
  orient(d, x, o);
  steady_points(mid);
  out.fit = pivot_calibration(std::span(steady).subspan(lo, hi - lo),
                              std::span(o.at_readings).subspan(lo, hi - lo), final_params);
  out.fit.tip_offset = block(x, kTip);
  out.fit.pivot = cup_at(s, x, mid);
  double sum = 0.0;
  out.fit.max_residual_m = 0.0;
  for (std::size_t i = lo; i < hi; ++i) {
    const double e = (steady[i] + o.at_readings[i] * out.fit.tip_offset - out.fit.pivot).norm();
    sum += e * e;
    out.fit.max_residual_m = std::max(out.fit.max_residual_m, e);
  }
  out.fit.rms_residual_m = std::sqrt(sum / static_cast<double>(hi - lo));
  // The balancer's slow error cannot move the cup's reading faster than it wanders; a
  // reading that did moved because the tip slid in the cup.
  for (int i = 0; i + 1 < s.knots; ++i) {
    const double rate =
        (x.segment<3>(kKnots + 3 * i + 3) - x.segment<3>(kKnots + 3 * i)).norm() / s.knot_spacing_s;
    out.fastest_drift_ms = std::max(out.fastest_drift_ms, rate);
  }
  if (out.fit.verdict == PivotVerdict::Ok && (out.fit.rms_residual_m > params.max_rms_residual_m ||
                                              out.fastest_drift_ms > refine.max_drift_rate_ms)) {
    out.fit.verdict = PivotVerdict::NotAPivot;
  }
  out.fit.samples = static_cast<int>(n);
  out.fit.trimmed = static_cast<int>(n - (hi - lo));
  out.fit.first = static_cast<int>(lo);
  out.fit.last = static_cast<int>(hi);
  out.gyro_bias = block(x, kGyroBias);
  out.gyro_gain = block(x, kGyroGain);
  out.balancer_drift_m =
      cup_at(s, x, d.motion.point_t[hi - 1]) - cup_at(s, x, d.motion.point_t[lo]);
  out.start_correction_deg = block(x, kTurn).norm() * 180.0 / std::numbers::pi;
  return out;
}

} // namespace fastrack::fusion
