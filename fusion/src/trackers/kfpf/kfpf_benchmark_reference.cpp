// Per-particle-covariance KF-PF for the benchmark (kfpf_benchmark_reference.hpp).
#include <fastrack/fusion/quaternion.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_benchmark_reference.hpp>
#include <fastrack/fusion/trackers/kfpf/kfpf_position_filter.hpp>

#include <algorithm>
#include <cmath>

namespace fastrack::fusion {

KfPfBenchmarkReference::KfPfBenchmarkReference(const StationModel& station,
                                               const KfPfParams& params, std::uint64_t seed)
    : station_(station)
    , params_(params)
    , random_(seed) {
  particles_.resize(static_cast<std::size_t>(std::max(1, params_.particles)));
  scratch_ = particles_;
  weights_.assign(particles_.size(), 0.0);
}

void KfPfBenchmarkReference::reset(const Eigen::Quaterniond& orientation,
                                   const Eigen::Vector3d& position, const Eigen::Vector3d& bias) {
  bias_ = bias;
  const auto& pf = params_.position;
  for (auto& p : particles_) {
    const Eigen::Vector3d r(random_.normal(), random_.normal(), random_.normal());
    p.q = orientation * rotation_vector_to_quaternion(params_.known_init_sigma * r);
    p.x.setZero();
    p.cov.setZero();
    for (int axis = 0; axis < 3; ++axis) {
      p.x[3 * axis] = position[axis];
      p.cov(3 * axis, 3 * axis) = pf.initial_position_sigma_m * pf.initial_position_sigma_m;
      p.cov(3 * axis + 1, 3 * axis + 1) =
          pf.initial_velocity_sigma_ms * pf.initial_velocity_sigma_ms;
      p.cov(3 * axis + 2, 3 * axis + 2) = pf.initial_accel_sigma_ms2 * pf.initial_accel_sigma_ms2;
    }
    p.innovation = 0.0;
  }
  started_ = false;
}

void KfPfBenchmarkReference::predict(Particle& p, double dt) const {
  Mat9 f = Mat9::Identity();
  Mat9 q = Mat9::Zero();
  const Eigen::Matrix3d f3 = position_transition(dt);
  const Eigen::Matrix3d q3 = position_process_noise(dt, params_.position.jerk_density);
  for (int axis = 0; axis < 3; ++axis) {
    f.block<3, 3>(3 * axis, 3 * axis) = f3;
    q.block<3, 3>(3 * axis, 3 * axis) = q3;
  }
  p.x = f * p.x;
  p.cov = f * p.cov * f.transpose() + q;
}

void KfPfBenchmarkReference::update_imu(const ImuSample& sample) {
  const double dt = started_ ? std::clamp(seconds(sample.t - t_imu_), 0.0, 0.1) : 0.0;
  if (!started_) {
    t_kf_ = sample.t;
  }
  started_ = true;
  t_imu_ = sample.t;
  const Eigen::Vector3d omega = to_eigen(sample.gyro) - bias_;
  const double kf_dt = std::clamp(seconds(sample.t - t_kf_), 0.0, 0.1);
  t_kf_ = std::max(t_kf_, sample.t);
  noise_elapsed_s_ += dt;
  const bool noise_step = noise_elapsed_s_ >= params_.noise_period_s;
  const double sigma = params_.orientation_noise * std::sqrt(noise_elapsed_s_);
  if (noise_step) {
    noise_elapsed_s_ = 0.0;
  }
  Eigen::Matrix<double, 3, 9> h = Eigen::Matrix<double, 3, 9>::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    h(axis, 3 * axis + 2) = 1.0;
  }
  const double r = params_.position.accel_noise_ms2 * params_.position.accel_noise_ms2;
  for (auto& p : particles_) {
    p.q = integrate_body_rate(p.q, omega, dt);
    if (noise_step) {
      const Eigen::Vector3d n(random_.normal(), random_.normal(), random_.normal());
      p.q = (p.q * rotation_vector_to_quaternion(sigma * n)).normalized();
    }
    const Eigen::Vector3d a =
        p.q * to_eigen(sample.accel) - Eigen::Vector3d(0.0, 0.0, station_.gravity);
    predict(p, kf_dt);
    const Eigen::Matrix3d s = h * p.cov * h.transpose() + r * Eigen::Matrix3d::Identity();
    const Eigen::Matrix<double, 9, 3> k = p.cov * h.transpose() * s.inverse();
    p.x += k * (a - h * p.x);
    p.cov = (Mat9::Identity() - k * h) * p.cov;
  }
  window_elapsed_s_ += dt;
  if (window_elapsed_s_ >= params_.window_s) {
    resample();
  }
}

void KfPfBenchmarkReference::update_position(const PositionSample& sample) {
  const double dt = std::clamp(seconds(sample.t - t_kf_), 0.0, 0.1);
  t_kf_ = std::max(t_kf_, sample.t);
  Eigen::Matrix<double, 3, 9> h = Eigen::Matrix<double, 3, 9>::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    h(axis, 3 * axis) = 1.0;
  }
  const double r = params_.position.position_noise_m * params_.position.position_noise_m;
  for (auto& p : particles_) {
    predict(p, dt);
    const Eigen::Matrix3d s = h * p.cov * h.transpose() + r * Eigen::Matrix3d::Identity();
    const Eigen::Matrix<double, 9, 3> k = p.cov * h.transpose() * s.inverse();
    const Eigen::Vector3d e = to_eigen(sample.p) - h * p.x;
    p.innovation += e.squaredNorm() / (s.trace() / 3.0);
    p.x += k * e;
    p.cov = (Mat9::Identity() - k * h) * p.cov;
  }
}

void KfPfBenchmarkReference::resample() {
  window_elapsed_s_ = 0.0;
  double min_nis = particles_.front().innovation;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (particles_[i].innovation <= min_nis) {
      min_nis = particles_[i].innovation;
      best_ = i;
    }
  }
  double total = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    weights_[i] =
        std::exp(-(particles_[i].innovation - min_nis) / (2.0 * params_.innovation_temperature));
    total += weights_[i];
  }
  const double step = total / static_cast<double>(particles_.size());
  double u = random_.uniform() * step;
  double cumulative = weights_[0];
  std::size_t from = 0;
  for (std::size_t j = 0; j < particles_.size(); ++j) {
    while (cumulative < u && from + 1 < particles_.size()) {
      cumulative += weights_[++from];
    }
    scratch_[j] = particles_[from];
    scratch_[j].innovation = 0.0;
    if (from == best_) {
      best_ = j;
    }
    u += step;
  }
  std::swap(particles_, scratch_);
}

Eigen::Quaterniond KfPfBenchmarkReference::orientation() const {
  return particles_[std::min(best_, particles_.size() - 1)].q;
}

} // namespace fastrack::fusion
