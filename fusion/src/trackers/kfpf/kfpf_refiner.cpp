// The KF-PF's error-state refiner (kfpf_refiner.hpp).
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_refiner.hpp>

#include <algorithm>
#include <cmath>

namespace fastrack::fusion {

namespace {
using Vec15 = Eigen::Matrix<double, 15, 1>;
constexpr int kP = 0;
constexpr int kV = 3;
constexpr int kTheta = 6;
constexpr int kBg = 9;
constexpr int kBa = 12;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}
/// Starts the next batch of samples the refiner sums between its updates.
void clear_pending(RefinerState& s) {
  s.pending_dt = 0.0;
  s.pending_force.setZero();
  s.pending_c.setZero();
  s.pending_qv = 0.0;
  s.pending_qa = 0.0;
  s.pending_rate.setZero();
  s.pending_rest = 0;
  s.pending_all_rest = true;
}

} // namespace

void ErrorStateRefiner::seed(RefinerState& s, const Eigen::Quaterniond& q,
                             const Eigen::Matrix3d& attitude_cov, const Eigen::Vector3d& p,
                             const Eigen::Vector3d& v, const Eigen::Vector3d& gyro_bias,
                             bool keep_biases) const {
  const bool had = s.engaged;
  const Eigen::Matrix3d bg_cov = s.cov.block<3, 3>(kBg, kBg);
  const Eigen::Matrix3d ba_cov = s.cov.block<3, 3>(kBa, kBa);
  s.q = q.normalized();
  s.p = p;
  s.v = v;
  s.cov.setZero();
  const double r = params_.position_noise_m;
  s.cov.block<3, 3>(kP, kP).diagonal().setConstant(r * r);
  const double sv = params_.initial_velocity_sigma;
  s.cov.block<3, 3>(kV, kV).diagonal().setConstant(sv * sv);
  s.cov.block<3, 3>(kTheta, kTheta) = attitude_cov;
  if (keep_biases && had) {
    s.cov.block<3, 3>(kBg, kBg) = bg_cov;
    s.cov.block<3, 3>(kBa, kBa) = ba_cov;
  } else {
    s.gyro_bias = gyro_bias;
    s.accel_bias.setZero();
    const double bg = params_.initial_gyro_bias_sigma;
    const double ba = params_.initial_accel_bias_sigma;
    s.cov.block<3, 3>(kBg, kBg).diagonal().setConstant(bg * bg);
    s.cov.block<3, 3>(kBa, kBa).diagonal().setConstant(ba * ba);
  }
  clear_pending(s);
  s.engaged = true;
  ++s.seeds;
}

void ErrorStateRefiner::widen_gyro_bias(RefinerState& s, const Eigen::Vector3d& sigma) const {
  for (int i = 0; i < 3; ++i) {
    double& variance = s.cov(kBg + i, kBg + i);
    variance = std::max(variance, sigma[i] * sigma[i]);
  }
}

void ErrorStateRefiner::predict(RefinerState& s, const Eigen::Vector3d& raw_rate,
                                const Eigen::Vector3d& force, double gravity, double dt,
                                bool at_rest, bool trust_force) const {
  // The measurements' own consistency (kfpf_refiner.hpp, vibration_time_s):
  // Var(x_k − x_{k−1}) = 2σ² for white noise of σ per sample.
  if (s.previous_samples >= 1 && dt > 0.0) {
    const double alpha = std::min(1.0, dt / params_.vibration_time_s);
    const double df = (force - s.previous_force).squaredNorm() / 6.0;
    const double dr = (raw_rate - s.previous_rate).squaredNorm() / 6.0;
    s.force_variance += alpha * (df - s.force_variance);
    s.rate_variance += alpha * (dr - s.rate_variance);
    if (params_.slow_force_tau_s > 0.0) {
      // For white noise of σ² per sample this is σ² too (α/(2 − α) more): the two agree
      // where the noise is white and differ where it is coloured.
      const double beta = std::min(1.0, dt / params_.slow_force_tau_s);
      s.slow_force += beta * (force - s.slow_force);
      const double dv = (force - s.slow_force).squaredNorm() / 3.0;
      s.slow_variance += alpha * (dv - s.slow_variance);
    }
  } else if (s.previous_samples == 0) {
    s.slow_force = force;
  }
  s.previous_force2 = s.previous_force;
  s.previous_rate2 = s.previous_rate;
  s.previous_force = force;
  s.previous_rate = raw_rate;
  s.previous_samples = std::min(s.previous_samples + 1, 2);
  if (!s.engaged || dt <= 0.0) {
    return;
  }
  const Eigen::Vector3d omega =
      at_rest ? Eigen::Vector3d::Zero() : Eigen::Vector3d(raw_rate - s.gyro_bias);
  const Eigen::Matrix3d c = s.q.toRotationMatrix();
  const Eigen::Vector3d f_fixed = c * (force - s.accel_bias);
  if (trust_force) {
    const Eigen::Vector3d acc = f_fixed - Eigen::Vector3d(0.0, 0.0, gravity);
    s.p += s.v * dt + 0.5 * acc * (dt * dt);
    s.v += acc * dt;
    s.pending_force += f_fixed * dt;
    s.pending_c += c * dt;
  } else {
    s.p += s.v * dt;
  }
  if (!at_rest) {
    // q ⊗ exp(½ω dt), the series to fourth order in the half angle (as the particles').
    const Eigen::Vector3d r = 0.5 * dt * omega;
    const double r2 = r.squaredNorm();
    const double sv = 1.0 - r2 * (1.0 / 6.0 - r2 / 120.0);
    const Eigen::Quaterniond dq(1.0 - r2 * (0.5 - r2 / 24.0), sv * r.x(), sv * r.y(), sv * r.z());
    s.q = (s.q * dq).normalized();
  }
  // Process noise per sample: the density's, or the measured noise of one sample.
  const double qv = std::max(
      {params_.accel_noise * params_.accel_noise, s.force_variance * dt, s.slow_variance * dt});
  const double qa = std::max(params_.gyro_noise * params_.gyro_noise, s.rate_variance * dt);
  s.pending_qv += qv * dt;
  s.pending_qa += at_rest ? 0.0 : qa * dt;
  s.pending_dt += dt;
  s.since_position_s += dt;
  if (at_rest) {
    s.pending_rate += raw_rate;
    ++s.pending_rest;
  } else {
    s.pending_all_rest = false;
  }
  if (s.pending_dt >= params_.covariance_period_s) {
    propagate_covariance(s);
  }
}

void ErrorStateRefiner::propagate_covariance(RefinerState& s) const {
  const double t = s.pending_dt;
  if (t <= 0.0) {
    return;
  }
  // F = I + A·T over the period, with A's force and rotation the period's means
  // (Σ C f dt and Σ C dt); F P Fᵀ in two sparse products.
  const Eigen::Matrix3d sf = skew(s.pending_force);
  const Eigen::Matrix3d& ct = s.pending_c;
  auto& p = s.cov;
  Eigen::Matrix<double, 15, 15> m = p;
  m.middleRows<3>(kP) += t * p.middleRows<3>(kV);
  m.middleRows<3>(kV).noalias() -= sf * p.middleRows<3>(kTheta);
  m.middleRows<3>(kV).noalias() -= ct * p.middleRows<3>(kBa);
  m.middleRows<3>(kTheta).noalias() -= ct * p.middleRows<3>(kBg);
  p = m;
  p.middleCols<3>(kP) += t * m.middleCols<3>(kV);
  p.middleCols<3>(kV).noalias() -= m.middleCols<3>(kTheta) * sf.transpose();
  p.middleCols<3>(kV).noalias() -= m.middleCols<3>(kBa) * ct.transpose();
  p.middleCols<3>(kTheta).noalias() -= m.middleCols<3>(kBg) * ct.transpose();
  for (int i = 0; i < 3; ++i) {
    p(kV + i, kV + i) += s.pending_qv;
    p(kTheta + i, kTheta + i) += s.pending_qa;
    p(kBg + i, kBg + i) += params_.gyro_bias_walk * params_.gyro_bias_walk * t;
    p(kBa + i, kBa + i) += params_.accel_bias_walk * params_.accel_bias_walk * t;
  }
  const bool rest = s.pending_all_rest && s.pending_rest > 0;
  const Eigen::Vector3d mean_rate =
      rest ? Eigen::Vector3d(s.pending_rate / s.pending_rest) : Eigen::Vector3d::Zero();
  const int rest_samples = s.pending_rest;
  clear_pending(s);
  if (!rest) {
    return;
  }
  // At rest: v = 0 and the mean rate is the bias (the period's samples averaged),
  // one 6-row update.
  Eigen::Matrix<double, 6, 15> h = Eigen::Matrix<double, 6, 15>::Zero();
  h.block<3, 3>(0, kV).setIdentity();
  h.block<3, 3>(3, kBg).setIdentity();
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = -s.v;
  e.tail<3>() = mean_rate - s.gyro_bias;
  Eigen::Matrix<double, 6, 6> r = Eigen::Matrix<double, 6, 6>::Zero();
  const double sv = params_.rest_velocity_sigma;
  const double sr = params_.rest_rate_sigma;
  r.diagonal().head<3>().setConstant(sv * sv);
  r.diagonal().tail<3>().setConstant(std::max(sr * sr, s.rate_variance) / rest_samples);
  const Eigen::Matrix<double, 15, 6> ph = p * h.transpose();
  const Eigen::Matrix<double, 6, 6> sm = h * ph + r;
  const Eigen::Matrix<double, 15, 6> k = ph * sm.inverse();
  correct(s, k * e);
  p -= k * ph.transpose();
  p = 0.5 * (p + p.transpose()).eval();
}

void ErrorStateRefiner::update_position(RefinerState& s, const Eigen::Vector3d& z) const {
  if (!s.engaged) {
    return;
  }
  propagate_covariance(s);
  auto& p = s.cov;
  const double r = params_.position_noise_m * params_.position_noise_m;
  const Eigen::Matrix3d sm = p.block<3, 3>(kP, kP) + r * Eigen::Matrix3d::Identity();
  const Eigen::Matrix<double, 15, 3> pht = p.middleCols<3>(kP);
  const Eigen::Matrix3d sm_inv = sm.inverse();
  Eigen::Matrix<double, 15, 3> k = pht * sm_inv;
  const Eigen::Vector3d e = z - s.p;
  // The innovations' observed size against the predicted S (RefinerParams::
  // innovation_time_s): their normalised square per axis, averaged.
  if (params_.innovation_time_s > 0.0 && s.since_position_s > 0.0) {
    const double alpha = std::min(1.0, s.since_position_s / params_.innovation_time_s);
    s.innovation_ratio += alpha * (e.dot(sm_inv * e) / 3.0 - s.innovation_ratio);
  }
  s.since_position_s = 0.0;
  const double excess = params_.innovation_time_s > 0.0 ? s.innovation_ratio : 1.0;
  if (excess <= 1.0) {
    correct(s, k * e);
    p.noalias() -= k * pht.transpose();
  } else {
    // The attitude is corrected against the observed innovation covariance, excess·S.
    k.middleRows<3>(kTheta) /= excess;
    correct(s, k * e);
    // Joseph form, as the gain is no longer the optimal one:
    // P ← (I − KH) P (I − KH)ᵀ + K R Kᵀ.
    const Eigen::Matrix<double, 15, 15> a = p - k * pht.transpose();
    p = a;
    p.noalias() -= a.middleCols<3>(kP) * k.transpose();
    p.noalias() += r * k * k.transpose();
  }
  p = 0.5 * (p + p.transpose()).eval();
}

void ErrorStateRefiner::update_attitude(RefinerState& s, const Eigen::Quaterniond& z,
                                        const Eigen::Matrix3d& r) const {
  if (!s.engaged) {
    return;
  }
  propagate_covariance(s);
  Eigen::Quaterniond d = z * s.q.conjugate();
  if (d.w() < 0.0) {
    d.coeffs() = -d.coeffs();
  }
  const Eigen::AngleAxisd aa(d);
  const Eigen::Vector3d e = aa.angle() * aa.axis();
  auto& p = s.cov;
  const Eigen::Matrix3d sm = p.block<3, 3>(kTheta, kTheta) + r;
  const Eigen::Matrix<double, 15, 3> pht = p.middleCols<3>(kTheta);
  const Eigen::Matrix<double, 15, 3> k = pht * sm.inverse();
  correct(s, k * e);
  p.noalias() -= k * pht.transpose();
  p = 0.5 * (p + p.transpose()).eval();
}

void ErrorStateRefiner::correct(RefinerState& s, const Vec15& dx) const {
  s.p += dx.segment<3>(kP);
  s.v += dx.segment<3>(kV);
  s.q = (rotation_vector_to_quaternion(dx.segment<3>(kTheta)) * s.q).normalized();
  s.gyro_bias += dx.segment<3>(kBg);
  s.accel_bias += dx.segment<3>(kBa);
}

double ErrorStateRefiner::distance2(const RefinerState& s, const Eigen::Quaterniond& cloud,
                                    const Eigen::Matrix3d& cloud_cov) const {
  Eigen::Quaterniond d = cloud * s.q.conjugate();
  if (d.w() < 0.0) {
    d.coeffs() = -d.coeffs();
  }
  const Eigen::AngleAxisd aa(d);
  const Eigen::Vector3d delta = aa.angle() * aa.axis();
  const double f = params_.fallback_floor_rad;
  const Eigen::Matrix3d c =
      s.cov.block<3, 3>(kTheta, kTheta) + cloud_cov + f * f * Eigen::Matrix3d::Identity();
  return delta.dot(c.ldlt().solve(delta));
}

} // namespace fastrack::fusion
