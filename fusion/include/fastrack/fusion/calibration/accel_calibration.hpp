// Six-pose accelerometer calibration without known angles (thesis Ch. 3,
// algorithms.md §1): per axis S = G·A + B, and at rest ‖A‖ = g_l (3-1).
// Iterative: start from any G > 0 and any B, solve the linearised system
// (3-15, 3-16) for c and d, turn them into a gain and bias correction (3-17),
// compose, repeat until the corrections vanish.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace fastrack::fusion {

/// Per-axis accelerometer model S = G·A + B (3-2): raw output S, true specific force A.
struct AccelGainBias {
  Eigen::Vector3d gain{1, 1, 1}; ///< G, raw units per m/s² (V/(m/s²) in the thesis)
  Eigen::Vector3d bias{0, 0, 0}; ///< B, raw units (V in the thesis)

  /// A = (S − B)/G (3-10).
  Eigen::Vector3d apply(const Eigen::Vector3d& raw) const {
    return (raw - bias).cwiseQuotient(gain);
  }
};

struct SixPoseCalibrationParams {
  /// g_l, m/s². The thesis lab: 9.8036 (Kitchener-Waterloo); Table 3-1 was simulated with 9.81.
  double gravity = 9.8036;
  /// Stop when |G̃ − 1| and |B̃| (in m/s², the corrected output's unit) are both below this.
  double tolerance = 1e-10;
  /// Give up after this many iterations (the thesis needed at most 3).
  int max_iterations = 20;
  /// Starting estimate Ĝ₀ > 0, B̂₀ (any values; the thesis uses unit gains and zero biases).
  AccelGainBias initial{};
  /// Poses the calibrator can hold (storage is reserved once at construction).
  std::size_t max_poses = 64;
};

struct SixPoseCalibrationState {
  AccelGainBias estimate{};                ///< Ĝ_k, B̂_k after `iterations` iterations
  Eigen::Vector3d last_gain_step{1, 1, 1}; ///< G̃_k of the last iteration
  Eigen::Vector3d last_bias_step{0, 0, 0}; ///< B̃_k of the last iteration (m/s²)
  int iterations = 0;                      ///< iterations applied so far
  bool converged = false; ///< the last iteration's corrections were below tolerance
};

/// Collects the mean raw output of each stationary pose, then iterates.
class SixPoseCalibrator {
public:
  explicit SixPoseCalibrator(const SixPoseCalibrationParams& params = {});

  /// Adds one stationary pose: the pose's *average* raw output (§3.4). Throws
  /// std::length_error beyond Params::max_poses.
  void add_pose(const Eigen::Vector3d& mean_raw);
  void clear_poses();
  std::size_t pose_count() const { return poses_.size(); }
  const std::vector<Eigen::Vector3d>& poses() const { return poses_; }

  /// One iteration, steps 1-5 of algorithms.md §1. Needs ≥ 6 poses (throws
  /// std::invalid_argument otherwise, or std::runtime_error if the poses do not
  /// span the model, e.g. rotated about one axis only). Returns true once converged.
  bool iterate();
  /// Iterates until converged or Params::max_iterations; returns converged().
  bool solve();

  const AccelGainBias& estimate() const { return state_.estimate; }
  int iterations() const { return state_.iterations; }
  bool converged() const { return state_.converged; }
  const SixPoseCalibrationParams& params() const { return params_; }
  const SixPoseCalibrationState& state() const { return state_; }
  void set_state(const SixPoseCalibrationState& state) { state_ = state; }
  void reset_state();

private:
  SixPoseCalibrationParams params_;
  SixPoseCalibrationState state_;
  std::vector<Eigen::Vector3d> poses_;
};

/// |‖A‖ − g| per pose after applying a model, m/s²: what a calibration leaves.
struct CalibrationResiduals {
  double rms = 0.0; ///< m/s²
  double max = 0.0; ///< m/s²
};

} // namespace fastrack::fusion
