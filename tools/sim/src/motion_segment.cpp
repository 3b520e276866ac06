#include <fastrack/sim/motion_segment.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace fastrack::sim {

namespace {

double clamp_tau(double tau, double duration) {
  return std::clamp(tau, 0.0, duration);
}

/// f(t) = e(t)·A·sin(ωt + φ) with e = sin⁴(πt/T); value and two derivatives.
struct Faded {
  double f = 0.0;
  double df = 0.0;
  double ddf = 0.0;
};

Faded faded_sine(double t, double duration, double amplitude, double omega, double phase,
                 double fade = 0.0) {
  // e = sin⁴(πt/T) over the whole duration, or over 2·fade at each end (1 between).
  const bool plateau = fade > 0.0 && 2.0 * fade < duration;
  const double span = plateau ? 2.0 * fade : duration;
  double u = t;
  if (plateau && t >= fade && t <= duration - fade) {
    u = fade; // the top of the fade: e = 1, e' = e'' = 0
  } else if (plateau && t > duration - fade) {
    u = span - (duration - t);
  }
  const double k = std::numbers::pi / span;
  const double s = std::sin(k * u);
  const double c = std::cos(k * u);
  const bool top = plateau && t >= fade && t <= duration - fade;
  // On the plateau e is 1 and flat: (sin⁴)'' at the top of the fade is −4k², not the
  // plateau's 0, so the derivatives are set, not taken from the fade's formula.
  const double e = top ? 1.0 : s * s * s * s;
  const double de = top ? 0.0 : 4.0 * s * s * s * c * k;
  const double dde = top ? 0.0 : (12.0 * s * s * c * c - 4.0 * s * s * s * s) * k * k;
  const double g = amplitude * std::sin(omega * t + phase);
  const double dg = amplitude * omega * std::cos(omega * t + phase);
  const double ddg = -omega * omega * g;
  return {e * g, de * g + e * dg, dde * g + 2.0 * de * dg + e * ddg};
}

} // namespace

Profile min_jerk(double tau, double duration) {
  const double u = std::clamp(tau / duration, 0.0, 1.0);
  const double u2 = u * u;
  const double u3 = u2 * u;
  Profile p;
  p.s = u3 * (10.0 - 15.0 * u + 6.0 * u2);
  p.ds = 30.0 * u2 * (1.0 - u) * (1.0 - u) / duration;
  p.dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration * duration);
  return p;
}

MotionSegment::MotionSegment(double duration)
    : duration_(duration) {
  if (!(duration > 0.0) || !std::isfinite(duration)) {
    throw std::invalid_argument("motion segment duration must be positive");
  }
}

HoldSegment::HoldSegment(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, double duration)
    : MotionSegment(duration)
    , p_(p)
    , q_(q.normalized()) {}

ToolMotion HoldSegment::at(double /*tau*/) const {
  ToolMotion m;
  m.p = p_;
  m.q = q_;
  return m;
}

MoveSegment::MoveSegment(const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0,
                         const Eigen::Vector3d& p1, const Eigen::Quaterniond& q1, double duration,
                         double arch_height)
    : MotionSegment(duration)
    , p0_(p0)
    , delta_(p1 - p0)
    , q0_(q0.normalized())
    , arch_(arch_height) {
  Eigen::Quaterniond d = q0_.conjugate() * q1.normalized();
  if (d.w() < 0.0) {
    d.coeffs() = -d.coeffs(); // the shorter way round
  }
  const Eigen::AngleAxisd aa(d);
  rotation_ = aa.angle() * aa.axis();
}

ToolMotion MoveSegment::at(double tau) const {
  const Profile pr = min_jerk(clamp_tau(tau, duration()), duration());
  const Eigen::Vector3d up(0, 0, 1);
  ToolMotion m;
  m.p = p0_ + pr.s * delta_ + arch_ * 4.0 * pr.s * (1.0 - pr.s) * up;
  m.v = pr.ds * delta_ + arch_ * 4.0 * (1.0 - 2.0 * pr.s) * pr.ds * up;
  m.a = pr.dds * delta_ + arch_ * 4.0 * ((1.0 - 2.0 * pr.s) * pr.dds - 2.0 * pr.ds * pr.ds) * up;
  const double angle = rotation_.norm();
  if (angle > 0.0) {
    m.q = q0_ * Eigen::Quaterniond(Eigen::AngleAxisd(pr.s * angle, rotation_ / angle));
  } else {
    m.q = q0_;
  }
  // Slerp turns about one body-fixed axis: w = ṡ·φ, ẇ = s̈·φ.
  m.w = pr.ds * rotation_;
  m.dw = pr.dds * rotation_;
  return m;
}

SpinSegment::SpinSegment(const Eigen::Vector3d& p, const Eigen::Quaterniond& q0,
                         const Eigen::Vector3d& axis, double angle, double duration)
    : MotionSegment(duration)
    , p_(p)
    , q0_(q0.normalized())
    , axis_(axis.normalized())
    , angle_(angle) {}

ToolMotion SpinSegment::at(double tau) const {
  const Profile pr = min_jerk(clamp_tau(tau, duration()), duration());
  ToolMotion m;
  m.p = p_;
  m.q = Eigen::Quaterniond(Eigen::AngleAxisd(pr.s * angle_, axis_)) * q0_;
  // Fixed-frame rate φ̇·u seen in the body; d/dt(Cᵀu)·φ̇ = −w×(Cᵀu)·φ̇ = 0 since w ∥ Cᵀu.
  const Eigen::Vector3d u_body = m.q.conjugate() * axis_;
  m.w = pr.ds * angle_ * u_body;
  m.dw = pr.dds * angle_ * u_body;
  return m;
}

PivotSegment::PivotSegment(const Eigen::Vector3d& cup, const Eigen::Vector3d& p0,
                           const Eigen::Quaterniond& q0, const Eigen::Vector3d& axis,
                           double amplitude, double duration)
    : MotionSegment(duration)
    , cup_(cup)
    , arm_(p0 - cup)
    , q0_(q0.normalized())
    , axis_(axis.normalized())
    , amplitude_(amplitude) {}

ToolMotion PivotSegment::at(double tau) const {
  const Profile pr = min_jerk(clamp_tau(tau, duration()), duration());
  const double k = 2.0 * std::numbers::pi;
  const double phi = amplitude_ * std::sin(k * pr.s);
  const double dphi = amplitude_ * k * std::cos(k * pr.s) * pr.ds;
  const double ddphi =
      amplitude_ * k * (std::cos(k * pr.s) * pr.dds - k * std::sin(k * pr.s) * pr.ds * pr.ds);
  const Eigen::AngleAxisd turn(phi, axis_);
  const Eigen::Vector3d r = turn * arm_; // the tracked point from the cup
  ToolMotion m;
  m.p = cup_ + r;
  // A rotation about a fixed axis through the cup: ṙ = φ̇ u×r, r̈ = φ̈ u×r + φ̇² u×(u×r).
  m.v = dphi * axis_.cross(r);
  m.a = ddphi * axis_.cross(r) + dphi * dphi * axis_.cross(axis_.cross(r));
  m.q = Eigen::Quaterniond(turn) * q0_;
  // As SpinSegment: the fixed axis seen in the body, w ∥ Cᵀu.
  const Eigen::Vector3d u_body = m.q.conjugate() * axis_;
  m.w = dphi * u_body;
  m.dw = ddphi * u_body;
  return m;
}

ShakeSegment::ShakeSegment(const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                           const ShakeShape& shape, double duration)
    : MotionSegment(duration)
    , p_(p)
    , q_(q.normalized())
    , shape_(shape) {
  shape_.wobble_axis.normalize();
}

SliceSegment::SliceSegment(std::shared_ptr<const MotionSegment> whole, double offset,
                           double duration)
    : MotionSegment(duration)
    , whole_(std::move(whole))
    , offset_(offset) {}

ToolMotion SliceSegment::at(double tau) const {
  return whole_->at(offset_ + clamp_tau(tau, duration()));
}

ToolMotion ShakeSegment::at(double tau) const {
  const double t = clamp_tau(tau, duration());
  const double omega = 2.0 * std::numbers::pi * shape_.frequency_hz;
  ToolMotion m;
  m.p = p_;
  for (int i = 0; i < 3; ++i) {
    const Faded f = faded_sine(t, duration(), shape_.amplitude[i],
                               omega * shape_.frequency_ratio[i], shape_.phase[i], shape_.fade_s);
    m.p[i] += f.f;
    m.v[i] = f.df;
    m.a[i] = f.ddf;
  }
  const Faded th = faded_sine(t, duration(), shape_.wobble_angle, omega * shape_.wobble_ratio, 0.0,
                              shape_.fade_s);
  m.q = q_ * Eigen::Quaterniond(Eigen::AngleAxisd(th.f, shape_.wobble_axis));
  m.w = th.df * shape_.wobble_axis;
  m.dw = th.ddf * shape_.wobble_axis;
  return m;
}

} // namespace fastrack::sim
