// Tip offset by pivot calibration, as optical trackers calibrate a pointer: the tip
// rests in a fixed cup while the tool is turned about it. For every sample i the
// tracked point p_i and the orientation R_i (tool -> fixed) satisfy
//   p_i + R_i t = c      (t: tip offset in the tool frame, c: the cup, fixed frame)
// i.e. [R_i  -I] [t; c] = -p_i, stacked over the samples and solved by linear least
// squares (SVD). Turning about one axis only leaves t along that axis undetermined;
// the condition number of the stacked system says how well both are determined, and
// the fit is refused above PivotParams::max_condition. The span's ends, where the tip
// settles into the cup or lifts out of it, are trimmed by their residual.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <span>

namespace fastrack::fusion {

struct PivotParams {
  /// Refuse above this condition number of the stacked system (σ_max / σ_min). A
  /// turn of ±10° about two axes gives about 60 with the tip 0.2 m away; no turn, ∞.
  double max_condition = 150.0;
  int min_samples = 20;
  /// Refuse above this RMS residual: the tip did not stay in one place (not a pivot).
  double max_rms_residual_m = 0.004;
  /// The span's ends are trimmed while their residual exceeds this times the median
  /// residual: about 4σ for a 3-D Gaussian residual, whose norm's median is 1.54σ.
  double trim_residual_ratio = 2.6;
  /// ... and this (m): residuals below it are within the balancer's repeatability.
  double trim_floor_m = 0.0005;
  /// At most this share of the samples is trimmed; a fit that wants more is refused
  /// by its residual.
  double max_trim_fraction = 0.2;
  int max_trim_passes = 20;
};

enum class PivotVerdict {
  Ok,
  TooFewSamples,
  TooLittleRotation, ///< ill-conditioned: the offset is not determined
  NotAPivot,         ///< the residual is too large: the tip moved
};
const char* to_string(PivotVerdict v);

struct PivotResult {
  PivotVerdict verdict = PivotVerdict::TooFewSamples;
  Eigen::Vector3d tip_offset{0, 0, 0}; ///< t, tool frame, m
  Eigen::Vector3d pivot{0, 0, 0};      ///< c, fixed frame, m
  double rms_residual_m = 0.0;         ///< of |p_i + R_i t - c| over the samples
  double max_residual_m = 0.0;
  double condition = 0.0;
  double rotation_deg = 0.0; ///< largest angle of any sample from the first
  int samples = 0;
  int trimmed = 0; ///< samples dropped from the span's ends (settling in, lifting out)
  int first = 0;   ///< the samples fitted: [first, last) of those given
  int last = 0;
};

/// `points[i]` and `orientations[i]` are one sample. Both spans must have the same size.
PivotResult pivot_calibration(std::span<const Eigen::Vector3d> points,
                              std::span<const Eigen::Quaterniond> orientations,
                              const PivotParams& params = {});

} // namespace fastrack::fusion
