// Six-pose accelerometer calibration, thesis Ch. 3 (algorithms.md §1).
#include <fastrack/fusion/calibration/accel_calibration.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>

namespace fastrack::fusion {

SixPoseCalibrator::SixPoseCalibrator(const SixPoseCalibrationParams& params)
    : params_(params) {
  if (!(params_.initial.gain.array() > 0.0).all()) {
    throw std::invalid_argument("SixPoseCalibrator: initial gains must be positive");
  }
  poses_.reserve(params_.max_poses);
  reset_state();
}

void SixPoseCalibrator::add_pose(const Eigen::Vector3d& mean_raw) {
  if (poses_.size() >= params_.max_poses) {
    throw std::length_error("SixPoseCalibrator: more than " + std::to_string(params_.max_poses) +
                            " poses");
  }
  poses_.push_back(mean_raw);
}

void SixPoseCalibrator::clear_poses() {
  poses_.clear();
}

void SixPoseCalibrator::reset_state() {
  state_ = {};
  state_.estimate = params_.initial;
}

bool SixPoseCalibrator::iterate() {
  const auto n = static_cast<Eigen::Index>(poses_.size());
  if (n < 6) {
    throw std::invalid_argument("six-pose calibration needs at least 6 stationary poses, got " +
                                std::to_string(n));
  }
  const double g2 = params_.gravity * params_.gravity;
  const AccelGainBias& est = state_.estimate;
  // [Accel]·[Cal] = [Error] (3-15): row j = [Âx² Ây² Âz² Âx Ây Âz], Error_j = ‖Â‖² − g² (3-11).
  Eigen::MatrixXd accel(n, 6);
  Eigen::VectorXd error(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Vector3d a = est.apply(poses_[static_cast<std::size_t>(j)]); // (3-10)
    accel.row(j) << a.x() * a.x(), a.y() * a.y(), a.z() * a.z(), a.x(), a.y(), a.z();
    error(j) = a.squaredNorm() - g2;
  }
  // Column equilibration before the solve: the Â² and Â columns can differ by
  // many orders of magnitude (Table 3-1 case 5 starts with Â ≈ 100).
  Eigen::VectorXd scale(6);
  for (Eigen::Index c = 0; c < 6; ++c) {
    const double m = accel.col(c).cwiseAbs().maxCoeff();
    scale(c) = m > 0.0 ? 1.0 / m : 1.0;
  }
  const Eigen::MatrixXd scaled = accel * scale.asDiagonal();
  // (3-16) for six poses, least squares beyond (choice, algorithms.md §1).
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(scaled);
  if (qr.rank() < 6) {
    throw std::runtime_error(
        "six-pose calibration: the poses do not determine all six parameters (rotate the "
        "sensor about at least two axes, poses at least 2 degrees apart)");
  }
  const Eigen::VectorXd cal = scale.cwiseProduct(qr.solve(error));

  Eigen::Vector3d gain_step;
  Eigen::Vector3d bias_step;
  for (int a = 0; a < 3; ++a) {
    const double one_minus_c = 1.0 - cal(a);
    if (one_minus_c == 0.0 || !std::isfinite(one_minus_c)) {
      throw std::runtime_error("six-pose calibration: singular gain correction");
    }
    gain_step(a) = 1.0 / std::sqrt(std::abs(one_minus_c)); // (3-17), positive by construction
    bias_step(a) = cal(3 + a) / (2.0 * one_minus_c);       // signed 1 − c: exact bias ratio
  }
  // Compose (3-9): B̂ ← B̂ + Ĝ·B̃, Ĝ ← Ĝ·G̃.
  state_.estimate.bias += est.gain.cwiseProduct(bias_step);
  state_.estimate.gain = est.gain.cwiseProduct(gain_step);
  state_.last_gain_step = gain_step;
  state_.last_bias_step = bias_step;
  ++state_.iterations;
  state_.converged = (gain_step.array() - 1.0).abs().maxCoeff() < params_.tolerance &&
                     bias_step.cwiseAbs().maxCoeff() < params_.tolerance;
  return state_.converged;
}

bool SixPoseCalibrator::solve() {
  while (!state_.converged && state_.iterations < params_.max_iterations) {
    iterate();
  }
  return state_.converged;
}

} // namespace fastrack::fusion
