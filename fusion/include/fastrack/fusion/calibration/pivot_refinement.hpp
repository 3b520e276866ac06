// Pivot calibration with the orientation over the pivot from the gyro, and the
// balancer's drift over it, fitted with the tip offset (choice beyond the thesis; a
// batch fit, as hand-eye calibration fits a robot's joints with the camera's poses).
//
// pivot_calibration() takes each sample's orientation as given, and the cup's reading
// as fixed. Neither holds to the millimetre the tip offset needs:
//   - The tracker's orientation is good to a few tenths of a degree, but not steadily:
//     when the tool starts to move its estimate shifts by up to 0.5°, and 0.3° across
//     the 165 mm from the tracked point to the tip is already 1 mm. Over the seconds of
//     a pivot the gyro alone is steadier: R_i = exp(δθ)·R0 · G_i, G_i the gyro's turn
//     since the span began, its bias b_g and gain k_g corrected. A pivot measures the
//     lever as an arc over an angle, so the gain matters (0.3 %, the 3DM-GX2's class,
//     is 0.5 mm of 165 mm); the balancer sees the lever's direction, which fixes both
//     the angle and the start δθ once the tool is turned about two axes.
//   - The balancer's reading of the cup wanders with its slow error (thesis §6.4.1,
//     Fig. 6-15: sinusoids of 0.1–0.3 rad/s), by as much over a 10 s pivot as the
//     whole budget. c(t) is a knot every drift_knot_s, interpolated, with the priors of
//     that error: its rate, and the rate's change.
// So: p_i + R_i t = c(t_i) for every reading, least squares over δθ, b_g, k_g, t and
// the knots (the biases and the gain with weak priors), by Gauss–Newton: the Jacobian
// by differences for the first twelve (each evaluation integrates the span once),
// exact for the knots. Turned about one axis only, R0 about it and t along it are not
// determined, and the fit is refused as pivot_calibration() refuses it.
//
// The accelerometer is left out on purpose: its own scale and cross-axis errors (0.3 %,
// 0.2°) tilt gravity's direction by about as much as the fit resolves; with it the
// simulated pivots came out worse (30 seeds: worst 1.26 mm against 0.53 mm without).
#pragma once

#include <fastrack/fusion/calibration/pivot_calibration.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace fastrack::fusion {

/// One pivot span: the gyro's samples and the balancer's readings over it, one clock.
struct PivotMotion {
  std::vector<double> rate_t;           ///< s: the IMU samples' times
  std::vector<Eigen::Vector3d> rates;   ///< tool frame, rad/s, calibration applied
  std::vector<double> point_t;          ///< s; readings outside the IMU's span are not used
  std::vector<Eigen::Vector3d> points;  ///< tracked point, fixed frame, m
  Eigen::Quaterniond start{1, 0, 0, 0}; ///< the tracker's orientation at rate_t.front()

  void clear();
};

struct PivotRefineParams {
  int max_iterations = 10; ///< per round
  /// Rounds of refinement and trimming the span's ends again on the refined fit.
  int max_rounds = 4;
  /// Stop once an iteration moves the tip offset by less than this (m).
  double step_m = 1e-7;
  double point_sigma_m = 0.0005; ///< a reading's spread about the model, per axis
  /// Priors, 1σ per axis. The gyro's bias: its in-run spread is ~0.2°/s, so 0.02 rad/s
  /// only keeps a pivot too short to show it from running away; its gain: 1 %.
  double gyro_bias_sigma_rad_s = 0.02;
  double gyro_gain_sigma = 0.01;
  /// The balancer's drift: its rate (balancer_drift.hpp's rate_sigma_ms), and the
  /// rate's change (the thesis' sinusoids: 7 mm at 0.3 rad/s change it by up to
  /// 0.63 mm/s²). The cup's reading is a knot every at most drift_knot_s.
  double drift_sigma_ms = 0.0008;
  double drift_accel_sigma_ms2 = 0.0006;
  double drift_knot_s = 1.0;
  /// Faster than this (m/s, between two knots) the cup's reading did not drift: the tip
  /// slid, and the fit is refused (NotAPivot). The thesis' slow error is at most 7 mm at
  /// 0.3 rad/s, 2.1 mm/s.
  double max_drift_rate_ms = 0.003;
};

struct PivotRefinement {
  PivotResult fit; ///< on the refined orientations; its verdict is the calibration's
  Eigen::Vector3d gyro_bias{0, 0, 0};        ///< b_g, tool frame, rad/s
  Eigen::Vector3d gyro_gain{0, 0, 0};        ///< k_g: ω = (ω_meas − b_g)·(1 + k_g)
  Eigen::Vector3d balancer_drift_m{0, 0, 0}; ///< the cup's reading moved this much over the fit
  double fastest_drift_ms = 0.0;             ///< the cup's reading's fastest, between knots
  double start_correction_deg = 0.0;         ///< |δθ|
  int iterations = 0;
};

PivotRefinement refine_pivot(const PivotMotion& motion, const PivotParams& params = {},
                             const PivotRefineParams& refine = {});

} // namespace fastrack::fusion
