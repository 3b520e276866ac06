// The tool's attitude and the gyro's bias without a rest: a restart while the
// operator is moving the tool, where Rules 6-1..6-3 find no rest to take them from.
//
// The specific force is the tracked point's acceleration plus gravity, seen in the
// tool's frame; the balancer sees the same acceleration in the fixed frame. Over
// pairs of blocks (acceleration_pairs.hpp) the force, turned into the frame of the
// first sample by the integrated gyro, gives u_k, and the balancer gives w_k, with
//   R0 · u_k = w_k + g·s_k·ẑ        (s_k: the pair's constant-acceleration scale),
// R0 the orientation at the first sample. Every pair is a vector observation of R0:
// Wahba's problem, solved by the SVD of the attitude profile matrix
// B = Σ (w_k + g s_k ẑ) u_kᵀ (Markley 1988, "Attitude determination using vector
// observations and the singular value decomposition"). Gravity dominates each pair,
// so the tilt is always determined; the heading is, too, once the horizontal
// accelerations point in more than one direction.
//
// Without a rest the gyro's bias is unknown too, and it matters: BROAD's IMU has
// 4–9 mrad/s, which tilts the integrated frame by a degree in two seconds, and a
// degree of tilt leaks 0.17 m/s² of gravity into the track. The same pairs see that
// leak, so the bias is fitted with the attitude: Gauss–Newton over the bias, the
// attitude solved exactly for each bias tried (variable projection), with a prior
// of the sensor's bias spread for the components the motion does not show.
//
// The samples are kept over the acquisition (capacity reserved up front, nothing
// allocated per sample) and the fit runs once, when ready().
#pragma once

#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <vector>

namespace fastrack::fusion {

struct AttitudeFromMotionParams {
  double gravity = 9.81; ///< m/s², the station's
  /// Block length, s: as the heading check's (a hand's motion moves the tool by much
  /// more than the balancer's noise over it).
  double block_s = 0.2;
  /// Samples kept before the fit, s: long enough that the bias's leak (growing with
  /// time) stands above the pairs' noise, short against one move between bolts.
  double duration_s = 2.0;
  /// Pairs the fit needs at least (each a full observation of the tilt).
  int min_pairs = 5;
  /// 1σ of the gyro's bias before the fit, rad/s: the prior where the motion does not
  /// show it (3DM-GX2: ±0.2°/s in-run bias stability on MicroStrain's data sheet;
  /// BROAD's IMU, measured at its rests: up to 9 mrad/s).
  double gyro_bias_sigma = 0.02;
  /// Without any balancer reading, after this long the mean force stands in for
  /// gravity (a hand's accelerations average out over seconds), s.
  double force_only_after_s = 3.0;
};

struct MotionImuSample {
  TimeNs t = 0;
  double dt = 0.0;
  Eigen::Vector3d rate{0, 0, 0};  ///< rad/s, tool frame
  Eigen::Vector3d force{0, 0, 0}; ///< m/s², tool frame
};

struct MotionPositionSample {
  TimeNs t = 0;
  Eigen::Vector3d p{0, 0, 0}; ///< tracked point, fixed frame
};

/// Everything the estimator changes (part of its user's State).
struct AttitudeFromMotionState {
  std::vector<MotionImuSample> imu;
  std::vector<MotionPositionSample> positions;
  double elapsed_s = 0.0; ///< of the kept samples
};

struct AttitudeFromMotionResult {
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity(); ///< now, tool -> fixed
  Eigen::Vector3d gyro_bias{0, 0, 0};                              ///< rad/s, tool frame
  Eigen::Vector3d gyro_bias_sigma{0, 0, 0}; ///< its 1σ per axis after the fit, rad/s
  /// The attitude's covariance (small rotations in the fixed frame, rad²): the
  /// residuals' variance over the pairs' information, Σ (|v|² I − v vᵀ) (Shuster &
  /// Oh 1981, the QUEST measurement model). Its (2, 2) element is the heading's: large
  /// when the horizontal accelerations were weak against the noise. Infinite
  /// (diagonal) when there was no balancer.
  Eigen::Matrix3d attitude_cov = Eigen::Matrix3d::Identity();
  int pairs = 0;
  double residual_ms2 = 0.0; ///< RMS of R0·u − w − g s ẑ over s, m/s²
};

class AttitudeFromMotion {
public:
  explicit AttitudeFromMotion(const AttitudeFromMotionParams& params = {})
      : params_(params) {}

  /// Reserves the buffers for twice the longest wait at this rate. Should they run out
  /// (a device reading faster than it said), the kept samples start again.
  void reserve(AttitudeFromMotionState& s, double imu_rate_hz) const;
  /// One IMU sample over (t − dt, t], tool frame: the rate as read (no bias removed).
  void add_imu(AttitudeFromMotionState& s, const Eigen::Vector3d& rate,
               const Eigen::Vector3d& force, TimeNs t, double dt) const;
  /// One balancer reading of the tracked point, fixed frame.
  void add_position(AttitudeFromMotionState& s, const Eigen::Vector3d& position, TimeNs t) const;

  /// Enough motion kept to fit (or, with no balancer, enough time for the mean force).
  bool ready(const AttitudeFromMotionState& s) const;
  /// The fit over what was kept: the attitude at the last sample, and the bias.
  AttitudeFromMotionResult solve(const AttitudeFromMotionState& s) const;

  const AttitudeFromMotionParams& params() const { return params_; }

private:
  static void restart_if_full(AttitudeFromMotionState& s);
  AttitudeFromMotionParams params_;
};

} // namespace fastrack::fusion
