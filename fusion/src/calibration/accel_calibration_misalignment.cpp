// Nine-parameter accelerometer model by Levenberg-Marquardt (beyond the thesis; see header).
#include <fastrack/fusion/calibration/accel_calibration_misalignment.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fastrack::fusion {
namespace {

using Params9 = Eigen::Matrix<double, 9, 1>;

// p = [m00 m01 m02 m11 m12 m22 b0 b1 b2]
Params9 pack(const AccelMisalignmentModel& model) {
  Params9 p;
  p << model.m(0, 0), model.m(0, 1), model.m(0, 2), model.m(1, 1), model.m(1, 2), model.m(2, 2),
      model.bias.x(), model.bias.y(), model.bias.z();
  return p;
}

AccelMisalignmentModel unpack(const Params9& p) {
  AccelMisalignmentModel model;
  model.m << p(0), p(1), p(2), 0.0, p(3), p(4), 0.0, 0.0, p(5);
  model.bias << p(6), p(7), p(8);
  return model;
}

} // namespace

AccelMisalignmentModel AccelMisalignmentModel::from(const AccelGainBias& six) {
  AccelMisalignmentModel model;
  model.m = six.gain.cwiseInverse().asDiagonal();
  model.bias = six.bias;
  return model;
}

NineParamCalibrator::NineParamCalibrator(const NineParamCalibrationParams& params)
    : params_(params) {
  poses_.reserve(params_.max_poses);
}

void NineParamCalibrator::add_pose(const Eigen::Vector3d& mean_raw) {
  if (poses_.size() >= params_.max_poses) {
    throw std::length_error("NineParamCalibrator: more than " + std::to_string(params_.max_poses) +
                            " poses");
  }
  poses_.push_back(mean_raw);
}

void NineParamCalibrator::clear_poses() {
  poses_.clear();
}

double NineParamCalibrator::cost_of(const AccelMisalignmentModel& model) const {
  double cost = 0.0;
  for (const auto& s : poses_) {
    const double r = model.apply(s).norm() - params_.gravity;
    cost += 0.5 * r * r;
  }
  return cost;
}

bool NineParamCalibrator::solve(const AccelMisalignmentModel& start) {
  if (poses_.size() < 9) {
    throw std::invalid_argument(
        "nine-parameter calibration needs at least 9 stationary poses, got " +
        std::to_string(poses_.size()));
  }
  state_ = {};
  state_.estimate = start;
  state_.cost = cost_of(start);
  Params9 p = pack(start);
  for (; state_.iterations < params_.max_iterations; ++state_.iterations) {
    // Normal equations of r_j = ‖M(S_j − B)‖ − g: ∂r/∂M_ik = u_i (S − B)_k, ∂r/∂B = −Mᵀu.
    Eigen::Matrix<double, 9, 9> jtj = Eigen::Matrix<double, 9, 9>::Zero();
    Params9 jtr = Params9::Zero();
    const AccelMisalignmentModel model = unpack(p);
    for (const auto& s : poses_) {
      const Eigen::Vector3d d = s - model.bias;
      const Eigen::Vector3d a = model.m * d;
      const double norm = a.norm();
      if (norm == 0.0) {
        continue;
      }
      const Eigen::Vector3d u = a / norm;
      const Eigen::Vector3d db = -model.m.transpose() * u;
      Params9 row;
      row << u.x() * d.x(), u.x() * d.y(), u.x() * d.z(), u.y() * d.y(), u.y() * d.z(),
          u.z() * d.z(), db.x(), db.y(), db.z();
      const double r = norm - params_.gravity;
      jtj += row * row.transpose();
      jtr += row * r;
    }
    // Marquardt's scaled damping copes with parameters of very different size.
    bool improved = false;
    Params9 step = Params9::Zero();
    for (int attempt = 0; attempt < 30 && !improved; ++attempt) {
      Eigen::Matrix<double, 9, 9> a = jtj;
      for (int i = 0; i < 9; ++i) {
        a(i, i) += state_.lambda * std::max(jtj(i, i), 1e-300);
      }
      step = a.ldlt().solve(-jtr);
      const double cost = cost_of(unpack(p + step));
      if (std::isfinite(cost) && cost <= state_.cost) {
        const double decrease = state_.cost - cost;
        improved = true;
        p += step;
        state_.estimate = unpack(p);
        const double old_cost = state_.cost;
        state_.cost = cost;
        state_.lambda = std::max(state_.lambda / 10.0, 1e-12);
        if (decrease <= params_.tolerance * std::max(old_cost, 1e-300) ||
            step.norm() <= params_.tolerance * (p.norm() + params_.tolerance)) {
          state_.converged = true;
        }
      } else {
        state_.lambda *= 10.0;
      }
    }
    if (!improved || state_.cost == 0.0) {
      state_.converged = true; // no step lowers the cost further: a minimum
    }
    if (state_.converged) {
      ++state_.iterations;
      break;
    }
  }
  return state_.converged;
}

namespace {

template <typename Model>
CalibrationResiduals residuals_of(const std::vector<Eigen::Vector3d>& poses, const Model& model,
                                  double gravity) {
  CalibrationResiduals out;
  if (poses.empty()) {
    return out;
  }
  double sum = 0.0;
  for (const auto& s : poses) {
    const double r = std::abs(model.apply(s).norm() - gravity);
    sum += r * r;
    out.max = std::max(out.max, r);
  }
  out.rms = std::sqrt(sum / static_cast<double>(poses.size()));
  return out;
}

} // namespace

CalibrationResiduals calibration_residuals(const std::vector<Eigen::Vector3d>& mean_raw,
                                           const AccelGainBias& model, double gravity) {
  return residuals_of(mean_raw, model, gravity);
}

CalibrationResiduals calibration_residuals(const std::vector<Eigen::Vector3d>& mean_raw,
                                           const AccelMisalignmentModel& model, double gravity) {
  return residuals_of(mean_raw, model, gravity);
}

} // namespace fastrack::fusion
