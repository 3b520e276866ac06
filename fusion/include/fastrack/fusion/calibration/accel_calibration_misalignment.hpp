// Nine-parameter accelerometer model: three scales, three biases and three
// misalignment terms, A = M·(S − B) with M upper triangular (the rotation part
// of a general M is unobservable from ‖A‖ alone, so it is fixed this way).
// Goes beyond the thesis' six-parameter model (algorithms.md §1: the thesis
// blames its 0.09 m/s² RMS residual on misalignment and cross-axis
// sensitivity). Solved by Levenberg-Marquardt on r_j = ‖M(S_j − B)‖ − g_l,
// started from the six-parameter solution.
#pragma once

#include <fastrack/fusion/calibration/accel_calibration.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace fastrack::fusion {

struct AccelMisalignmentModel {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity(); ///< M, upper triangular, m/s² per raw unit
  Eigen::Vector3d bias{0, 0, 0};                   ///< B, raw units

  Eigen::Vector3d apply(const Eigen::Vector3d& raw) const { return m * (raw - bias); }
  /// Per-axis gains G = 1/diag(M) (raw units per m/s²).
  Eigen::Vector3d gain() const { return m.diagonal().cwiseInverse(); }
  /// The unit-diagonal misalignment T with M = T·diag(1/G): A = T·((S − B)/G).
  Eigen::Matrix3d misalignment() const { return m * gain().asDiagonal(); }
  static AccelMisalignmentModel from(const AccelGainBias& six);
};

struct NineParamCalibrationParams {
  double gravity = 9.8036;    ///< g_l, m/s²
  double tolerance = 1e-12;   ///< stop when the relative cost decrease and step are below this
  int max_iterations = 100;   ///< Levenberg-Marquardt iterations
  std::size_t max_poses = 64; ///< storage reserved at construction
};

struct NineParamCalibrationState {
  AccelMisalignmentModel estimate{};
  double lambda = 1e-3; ///< current Levenberg-Marquardt damping
  double cost = 0.0;    ///< ½ Σ r_j², (m/s²)²
  int iterations = 0;
  bool converged = false;
};

class NineParamCalibrator {
public:
  explicit NineParamCalibrator(const NineParamCalibrationParams& params = {});

  void add_pose(const Eigen::Vector3d& mean_raw); ///< throws std::length_error when full
  void clear_poses();
  std::size_t pose_count() const { return poses_.size(); }

  /// Fits from a starting model (usually the six-parameter result). Needs ≥ 9 poses
  /// (std::invalid_argument). Returns converged().
  bool solve(const AccelMisalignmentModel& start);

  const AccelMisalignmentModel& estimate() const { return state_.estimate; }
  int iterations() const { return state_.iterations; }
  bool converged() const { return state_.converged; }
  const NineParamCalibrationState& state() const { return state_; }
  void set_state(const NineParamCalibrationState& state) { state_ = state; }
  void reset_state() { state_ = {}; }

private:
  double cost_of(const AccelMisalignmentModel& model) const;

  NineParamCalibrationParams params_;
  NineParamCalibrationState state_;
  std::vector<Eigen::Vector3d> poses_;
};

/// |‖model(S_j)‖ − g| over the poses, m/s².
CalibrationResiduals calibration_residuals(const std::vector<Eigen::Vector3d>& mean_raw,
                                           const AccelGainBias& model, double gravity);
CalibrationResiduals calibration_residuals(const std::vector<Eigen::Vector3d>& mean_raw,
                                           const AccelMisalignmentModel& model, double gravity);

} // namespace fastrack::fusion
