// The attitude and bias from motion (attitude_from_motion.hpp): Wahba's problem
// over the balancer's and the accelerometer's accelerations, the bias fitted by
// Gauss–Newton around it.
#include <fastrack/fusion/acceleration_pairs.hpp>
#include <fastrack/fusion/calibration/attitude_from_motion.hpp>
#include <fastrack/fusion/quaternion.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace fastrack::fusion {
namespace {

// Gauss–Newton: a few steps reach the bias to well below its noise (the problem is
// nearly linear in it); the step for the numeric Jacobian, rad/s.
constexpr int kIterations = 6;
constexpr double kJacobianStep = 1e-4;
constexpr double kConverged = 1e-6;
// An attitude the fit could not see: a variance no filter takes for information, rad².
constexpr double kUnknownVariance = 1e6;

/// The pairs of one replay of the kept samples, with the gyro's bias `bias` removed.
struct Replay {
  Eigen::Matrix<double, 3, Eigen::Dynamic> force_side;      ///< u_k, frame of the start
  Eigen::Matrix<double, 3, Eigen::Dynamic> fixed_side;      ///< w_k + g s_k ẑ
  Eigen::VectorXd scale;                                    ///< s_k
  Eigen::Quaterniond turn = Eigen::Quaterniond::Identity(); ///< last sample -> start
  int pairs = 0;
};

Replay replay(const AttitudeFromMotionState& s, const AttitudeFromMotionParams& params,
              const Eigen::Vector3d& bias) {
  Replay r;
  const auto capacity = static_cast<Eigen::Index>(s.positions.size());
  r.force_side.resize(3, capacity);
  r.fixed_side.resize(3, capacity);
  r.scale.resize(capacity);
  AccelerationPairsState<3> blocks;
  std::size_t j = 0;
  const auto take_positions_until = [&](TimeNs t) {
    while (j < s.positions.size() && s.positions[j].t <= t) {
      const auto& reading = s.positions[j++];
      const auto pair = add_pair_position(blocks, reading.p, reading.t, params.block_s);
      if (pair) {
        const auto k = static_cast<Eigen::Index>(r.pairs++);
        r.force_side.col(k) = pair->acceleration_side;
        // R0·u = w + g·s·ẑ: the fixed-frame side carries gravity's share of the force.
        r.fixed_side.col(k) =
            pair->position_side + params.gravity * pair->scale() * Eigen::Vector3d::UnitZ();
        r.scale[k] = pair->scale();
      }
    }
  };
  for (const auto& m : s.imu) {
    take_positions_until(m.t);
    if (m.dt <= 0.0) {
      continue;
    }
    const Eigen::Vector3d rate = m.rate - bias;
    // The force over the sample, in the frame of the start: turned by the rotation at
    // the sample's middle.
    const Eigen::Quaterniond middle =
        (r.turn * rotation_vector_to_quaternion(0.5 * m.dt * rate)).normalized();
    add_pair_acceleration(blocks, Eigen::Vector3d(middle * m.force), m.t, m.dt);
    r.turn = (r.turn * rotation_vector_to_quaternion(m.dt * rate)).normalized();
  }
  take_positions_until(s.imu.empty() ? TimeNs{0} : s.imu.back().t);
  return r;
}

/// Markley's SVD solution of Wahba's problem: R = U·diag(1, 1, det U · det V)·Vᵀ
/// maximises tr(Rᵀ B), B = Σ fixed·forceᵀ.
Eigen::Matrix3d wahba(const Replay& r) {
  const auto n = static_cast<Eigen::Index>(r.pairs);
  const Eigen::Matrix3d profile = r.fixed_side.leftCols(n) * r.force_side.leftCols(n).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(profile, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double d = svd.matrixU().determinant() * svd.matrixV().determinant();
  return svd.matrixU() * Eigen::Vector3d(1.0, 1.0, d).asDiagonal() * svd.matrixV().transpose();
}

/// The residuals (R0·u_k − fixed_k)/s_k, m/s², stacked, for the best R0 of the replay.
Eigen::VectorXd residuals(const Replay& r, const Eigen::Matrix3d& r0) {
  Eigen::VectorXd e(3 * r.pairs);
  for (int k = 0; k < r.pairs; ++k) {
    e.segment<3>(3 * k) = (r0 * r.force_side.col(k) - r.fixed_side.col(k)) / r.scale[k];
  }
  return e;
}

} // namespace

void AttitudeFromMotion::restart_if_full(AttitudeFromMotionState& s) {
  // The fit's attitude is the last kept sample's, so the kept samples must end now:
  // a buffer that ran out starts again (clear() keeps the capacity: no allocation).
  if (s.imu.size() == s.imu.capacity() || s.positions.size() == s.positions.capacity()) {
    s.imu.clear();
    s.positions.clear();
    s.elapsed_s = 0.0;
  }
}

void AttitudeFromMotion::reserve(AttitudeFromMotionState& s, double imu_rate_hz) const {
  // Twice the longest wait: room for a device reading up to twice its stated rate.
  const double kept_s = 2.0 * std::max(params_.duration_s, params_.force_only_after_s);
  const auto n = static_cast<std::size_t>(std::ceil(kept_s * std::max(imu_rate_hz, 1.0)));
  s.imu.reserve(n);
  s.positions.reserve(n); // a balancer reads no faster than the IMU (wire.md §2)
}

void AttitudeFromMotion::add_imu(AttitudeFromMotionState& s, const Eigen::Vector3d& rate,
                                 const Eigen::Vector3d& force, TimeNs t, double dt) const {
  restart_if_full(s);
  s.imu.push_back(MotionImuSample{t, dt, rate, force});
  s.elapsed_s += std::max(dt, 0.0);
}

void AttitudeFromMotion::add_position(AttitudeFromMotionState& s, const Eigen::Vector3d& position,
                                      TimeNs t) const {
  restart_if_full(s);
  s.positions.push_back(MotionPositionSample{t, position});
}

bool AttitudeFromMotion::ready(const AttitudeFromMotionState& s) const {
  if (s.imu.empty()) {
    return false;
  }
  const double block_pairs_s = static_cast<double>(params_.min_pairs + 1) * params_.block_s;
  const bool enough_positions =
      !s.positions.empty() &&
      seconds(s.positions.back().t - s.positions.front().t) >= block_pairs_s;
  if (enough_positions) {
    return s.elapsed_s >= params_.duration_s;
  }
  return s.elapsed_s >= params_.force_only_after_s;
}

AttitudeFromMotionResult AttitudeFromMotion::solve(const AttitudeFromMotionState& s) const {
  AttitudeFromMotionResult out;
  const double prior_sigma = params_.gyro_bias_sigma;
  out.gyro_bias_sigma.setConstant(prior_sigma);
  Replay r = replay(s, params_, Eigen::Vector3d::Zero());
  if (r.pairs < params_.min_pairs) {
    // No balancer to compare with: the mean force is gravity's direction (tilt only,
    // heading zero, the bias unknown).
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Quaterniond turn = Eigen::Quaterniond::Identity();
    for (const auto& m : s.imu) {
      mean += (turn * m.force) * m.dt;
      turn = (turn * rotation_vector_to_quaternion(m.dt * m.rate)).normalized();
    }
    out.attitude_cov = Eigen::Matrix3d::Identity() * kUnknownVariance;
    if (mean.squaredNorm() > 0.0) {
      const Eigen::Quaterniond r0 =
          Eigen::Quaterniond::FromTwoVectors(mean, Eigen::Vector3d::UnitZ());
      out.orientation = (r0 * turn).normalized();
    }
    out.pairs = r.pairs;
    return out;
  }
  // Gauss–Newton over the bias, the attitude solved exactly for each (variable
  // projection), with the prior b ~ N(0, σ_b²) weighed against the residuals' own
  // variance.
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  Eigen::Matrix3d normal = Eigen::Matrix3d::Identity();
  double variance = 1.0;
  for (int iteration = 0; iteration < kIterations; ++iteration) {
    const Eigen::VectorXd e = residuals(r, wahba(r));
    variance = std::max(e.squaredNorm() / std::max(1.0, static_cast<double>(e.size() - 6)), 1e-6);
    Eigen::MatrixXd jacobian(e.size(), 3);
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d step = bias + kJacobianStep * Eigen::Vector3d::Unit(a);
      const Replay ra = replay(s, params_, step);
      if (ra.pairs != r.pairs) {
        return out; // cannot happen: the pairs depend on the readings' times alone
      }
      jacobian.col(a) = (residuals(ra, wahba(ra)) - e) / kJacobianStep;
    }
    const double prior = variance / (prior_sigma * prior_sigma);
    normal = jacobian.transpose() * jacobian + prior * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d gradient = jacobian.transpose() * e + prior * bias;
    const Eigen::Vector3d delta = -normal.ldlt().solve(gradient);
    bias += delta;
    r = replay(s, params_, bias);
    if (delta.norm() < kConverged) {
      break;
    }
  }
  const Eigen::VectorXd e = residuals(r, wahba(r));
  const Eigen::Matrix3d r0 = wahba(r);
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  for (int k = 0; k < r.pairs; ++k) {
    const Eigen::Vector3d v = r.fixed_side.col(k) / r.scale[k];
    information += v.squaredNorm() * Eigen::Matrix3d::Identity() - v * v.transpose();
  }
  const double e_variance = e.squaredNorm() / std::max(1.0, static_cast<double>(e.size() - 6));
  // The balancer's noise in v adds 2σ² per pair to every direction of Σ (|v|² I − v vᵀ)
  // (E[|n|² I − n nᵀ] = 3σ² I − σ² I): taken out, a direction whose signal does not
  // stand above it (a resting tool's heading) is one the pairs did not see.
  const double noise_information = 2.0 * static_cast<double>(r.pairs) * e_variance;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(information);
  Eigen::Vector3d variances;
  for (int a = 0; a < 3; ++a) {
    const double signal = eigen.eigenvalues()[a] - noise_information;
    variances[a] = signal > noise_information ? e_variance / signal : kUnknownVariance;
  }
  out.attitude_cov =
      eigen.eigenvectors() * variances.asDiagonal() * eigen.eigenvectors().transpose();
  const Eigen::Matrix3d bias_cov = variance * normal.inverse();
  // The bias's own uncertainty turns the attitude now too (the frame was integrated
  // with it): J Σ_b Jᵀ, J the attitude's change per unit of bias, fixed frame.
  const Eigen::Quaterniond now = (Eigen::Quaterniond(r0) * r.turn).normalized();
  Eigen::Matrix3d turn_per_bias;
  for (int a = 0; a < 3; ++a) {
    const Replay ra = replay(s, params_, bias + kJacobianStep * Eigen::Vector3d::Unit(a));
    const Eigen::Quaterniond qa = (Eigen::Quaterniond(wahba(ra)) * ra.turn).normalized();
    const Eigen::AngleAxisd change(qa * now.conjugate());
    turn_per_bias.col(a) = change.axis() * change.angle() / kJacobianStep;
  }
  out.attitude_cov += turn_per_bias * bias_cov * turn_per_bias.transpose();
  out.orientation = now;
  out.gyro_bias = bias;
  out.gyro_bias_sigma = bias_cov.diagonal().cwiseSqrt();
  out.pairs = r.pairs;
  out.residual_ms2 =
      std::sqrt(e.squaredNorm() / static_cast<double>(std::max<Eigen::Index>(1, e.size())));
  return out;
}

} // namespace fastrack::fusion
