// Estimate of the balancer's slowly varying error (balancer_drift.hpp).
#include <fastrack/fusion/trackers/kfpf/balancer_drift.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace fastrack::fusion {

namespace {
using Matrix39 = Eigen::Matrix<double, 3, 9>;

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}
} // namespace

void BalancerDrift::reset(const BalancerDriftParams& params, double sigma_m, double bound_m) {
  params_ = params;
  offset_var_ = sigma_m * sigma_m;
  bound_m_ = bound_m;
  resting_ = false;
  x_.setZero();
  p_.setZero();
  p_.topLeftCorner<3, 3>() = offset_var_ * Eigen::Matrix3d::Identity();
  // The rate's stationary spread is ωσₑ (a sinusoid's rate and offset RMS are Aω/√2
  // and A/√2).
  const double w = std::max(params_.frequency_rad_s, 1e-3); // as predict() has it
  p_.block<3, 3>(3, 3) = w * w * offset_var_ * Eigen::Matrix3d::Identity();
}

void BalancerDrift::predict(double dt) {
  if (dt <= 0.0) {
    return;
  }
  // Per axis ė = r, ṙ = −ω²e − 2ζωr + w: x ← F x, P ← F P Fᵀ + Q, with F the exact
  // transition of that damped oscillator (the rest point does not move) and Q what
  // keeps the process at its stationary covariance diag(σₑ², ω²σₑ²).
  const double w = std::max(params_.frequency_rad_s, 1e-3); // no division by zero below
  const double zeta = std::clamp(params_.damping_ratio, 0.05, 0.95);
  const double decay = zeta * w;
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  const double envelope = std::exp(-decay * dt);
  const double c = std::cos(wd * dt);
  const double sn = std::sin(wd * dt);
  Eigen::Matrix2d phi;
  phi << envelope * (c + decay / wd * sn), envelope * sn / wd, -envelope * w * w / wd * sn,
      envelope * (c - decay / wd * sn);
  const Eigen::Matrix2d stationary = Eigen::Vector2d(offset_var_, w * w * offset_var_).asDiagonal();
  const Eigen::Matrix2d q = stationary - phi * stationary * phi.transpose();
  Covariance f = Covariance::Identity();
  f.topLeftCorner<3, 3>() *= phi(0, 0);
  f.block<3, 3>(0, 3) = phi(0, 1) * Eigen::Matrix3d::Identity();
  f.block<3, 3>(3, 0) = phi(1, 0) * Eigen::Matrix3d::Identity();
  f.block<3, 3>(3, 3) *= phi(1, 1);
  x_ = f * x_;
  p_ = f * p_ * f.transpose();
  if (resting_) {
    older_.age_s += dt;
    newer_.age_s += dt;
    if (newer_.age_s >= params_.rest_rollback_s) {
      older_ = newer_;
      newer_ = Snapshot{x_, p_, 0.0, last_reading_};
    }
  }
  for (Eigen::Index i = 0; i < 3; ++i) {
    p_(i, i) += q(0, 0);
    p_(i, 3 + i) += q(0, 1);
    p_(3 + i, i) += q(1, 0);
    p_(3 + i, 3 + i) += q(1, 1);
  }
}

bool BalancerDrift::measure_at_rest(const Eigen::Vector3d& reading) {
  const double noise = params_.reading_sigma_m * params_.reading_sigma_m;
  if (!resting_) {
    // The rest point r = z − e − v: its estimate and covariance come from the
    // offset's, negatively correlated with it.
    resting_ = true;
    x_.tail<3>() = reading - x_.head<3>();
    p_.block<3, 9>(6, 0) = -p_.block<3, 9>(0, 0);
    p_.block<9, 3>(0, 6) = -p_.block<9, 3>(0, 0);
    p_.bottomRightCorner<3, 3>() = p_.topLeftCorner<3, 3>() + noise * Eigen::Matrix3d::Identity();
    older_ = Snapshot{x_, p_, 0.0, reading};
    newer_ = older_;
    last_reading_ = reading;
    return true;
  }
  const double moved = (reading - older_.reading).cwiseAbs().maxCoeff();
  if (moved > params_.rest_gate_m + params_.max_rate_ms * older_.age_s) {
    return false;
  }
  last_reading_ = reading;
  // z = e + r + v.
  const Eigen::Vector3d innovation = reading - x_.head<3>() - x_.tail<3>();
  Matrix39 h = Matrix39::Zero();
  h.leftCols<3>().setIdentity();
  h.rightCols<3>().setIdentity();
  update(h, innovation, noise * Eigen::Matrix3d::Identity());
  return true;
}

void BalancerDrift::end_rest() {
  if (!resting_) {
    return;
  }
  resting_ = false;
  // Back to the oldest snapshot, then on over the time since as if moving.
  const double age = older_.age_s;
  x_ = older_.x;
  p_ = older_.p;
  x_.tail<3>().setZero();
  p_.block<3, 9>(6, 0).setZero();
  p_.block<9, 3>(0, 6).setZero();
  predict(age);
}

void BalancerDrift::seat(const Eigen::Vector3d& point) {
  if (!resting_) {
    return;
  }
  Matrix39 h = Matrix39::Zero();
  h.rightCols<3>().setIdentity();
  const double noise = params_.holder_sigma_m * params_.holder_sigma_m;
  update(h, point - x_.tail<3>(), noise * Eigen::Matrix3d::Identity());
}

std::optional<BoltFixResult> BalancerDrift::fix_at_bolt(const Eigen::Vector3d& residual,
                                                        const Eigen::Vector3d& lever,
                                                        const Eigen::Matrix3d& orientation_cov) {
  // The reading is z = p + e and the corrected point z − ê; with the true tip at
  // the bolt, r = bolt − (z − ê + q̂l) = −ẽ − [a]×δθ + v, v ~ N(0, σ_bolt²I), with
  // δθ (prior orientation_cov) independent of this filter's states.
  const Eigen::Matrix3d a = cross_matrix(lever);
  Matrix39 h = Matrix39::Zero();
  h.leftCols<3>() = -Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d noise =
      a * orientation_cov * a.transpose() +
      params_.bolt_sigma_m * params_.bolt_sigma_m * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d s = h * p_ * h.transpose() + noise;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(s);
  // The caller's residual is against offset(), the bounded estimate; the filter's
  // innovation is against its own state.
  const Eigen::Vector3d innovation = residual + (offset() - x_.head<3>());
  const Eigen::Vector3d s_inv_r = ldlt.solve(innovation);
  if (innovation.dot(s_inv_r) > params_.gate_sigmas * params_.gate_sigmas) {
    return std::nullopt; // the residual's Mahalanobis length beyond the gate
  }
  BoltFixResult result;
  // K_θ = P_θ(−[a]×)ᵀS⁻¹ = P_θ[a]×S⁻¹.
  result.rotation = orientation_cov * a * s_inv_r;
  update(h, innovation, noise);
  return result;
}

void BalancerDrift::update(const Matrix39& h, const Eigen::Vector3d& innovation,
                           const Eigen::Matrix3d& noise) {
  const Eigen::Matrix3d s = h * p_ * h.transpose() + noise;
  const Eigen::Matrix<double, 9, 3> ph = p_ * h.transpose();
  const Eigen::Matrix<double, 3, 9> k_t = s.ldlt().solve(ph.transpose()); // Kᵀ = S⁻¹HP
  x_ += k_t.transpose() * innovation;
  p_ -= ph * k_t;
  p_ = 0.5 * (p_ + p_.transpose()).eval();
}

Eigen::Vector3d BalancerDrift::offset() const {
  // The station's max_error bounds the error's norm (5-17): the estimate is projected
  // onto that ball (Simon & Chia, "Kalman filtering with state equality constraints",
  // IEEE TAES 38(1), 2002, the estimate projection), for what the tracker uses only.
  // The filter itself runs unconstrained: a state clamped behind the covariance's back
  // leaves every later innovation unexplained, and the rate ran away to metres per second
  // while the offset sat at the bound (tilted faces, pneumatic seed 121: S1 12 mm).
  const Eigen::Vector3d e = x_.head<3>();
  const double norm = e.norm();
  return bound_m_ > 0.0 && norm > bound_m_ ? Eigen::Vector3d(e * (bound_m_ / norm)) : e;
}

} // namespace fastrack::fusion
