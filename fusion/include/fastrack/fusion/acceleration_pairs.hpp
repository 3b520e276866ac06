// The balancer's acceleration against the accelerometer's, with no noise model and
// no derivative of a noisy reading: pairs of consecutive blocks of time T1, T2.
//
// The second difference of the balancer's positions over the two blocks and the
// same combination of an acceleration integrated twice measure one thing (Taylor
// about the middle reading t1):
//   T1·(p2 − p1) − T2·(p1 − p0) = T1·∫[t1,t2] a(u)(t2 − u) du + T2·∫[t0,t1] a(u)(u − t0) du.
// The right side is formed from the IMU's samples, the left from three balancer
// readings. Velocity and position drop out, so nothing has to be known of them;
// a constant acceleration a gives a·T1·T2·(T1 + T2)/2 on both sides.
//
// Two users: the KF-PF's heading check (horizontal components, the tracked
// orientation applied) and the attitude from motion (all three components, in
// the frame of the first sample).
#pragma once

#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

#include <optional>

namespace fastrack::fusion {

template <int Dim>
struct AccelerationPairsState {
  using Vector = Eigen::Matrix<double, Dim, 1>;
  // The open block: since block_start.
  TimeNs block_start = 0;
  bool block_open = false;
  Vector force_sum = Vector::Zero();    ///< ∫ a du, m/s
  Vector force_moment = Vector::Zero(); ///< ∫ a (u − start) du, m
  // The block before it, closed at position_mid.
  bool have_previous = false;
  double previous_length_s = 0.0;
  Vector previous_moment = Vector::Zero();
  Vector position_start = Vector::Zero(); ///< the balancer at the previous block's start
  Vector position_mid = Vector::Zero();   ///< at the open block's start
};

/// The two sides of the identity for one pair of blocks.
template <int Dim>
struct AccelerationPair {
  using Vector = Eigen::Matrix<double, Dim, 1>;
  Vector acceleration_side = Vector::Zero(); ///< from the IMU's samples, m·s
  Vector position_side = Vector::Zero();     ///< from the balancer's readings, m·s
  double t1 = 0.0;                           ///< s
  double t2 = 0.0;                           ///< s
  /// What a constant acceleration of 1 m/s² gives on either side, s³.
  double scale() const { return 0.5 * t1 * t2 * (t1 + t2); }
};

/// A block this many times block_s long spans a gap in the readings (the optical
/// marker lost, a dropped SYNC): the Taylor pair across it is not comparable.
inline constexpr double kMaxAccelerationBlockFactor = 3.0;

/// One IMU sample's acceleration over (t − dt, t].
template <int Dim>
void add_pair_acceleration(AccelerationPairsState<Dim>& s,
                           const Eigen::Matrix<double, Dim, 1>& acceleration, TimeNs t, double dt) {
  if (!s.block_open || dt <= 0.0) {
    return;
  }
  // The sample covers (t − dt, t]: its moment at the interval's middle.
  const double since = seconds(t - s.block_start) - 0.5 * dt;
  const Eigen::Matrix<double, Dim, 1> a = acceleration * dt;
  s.force_sum += a;
  s.force_moment += a * since;
}

/// One balancer reading: closes the open block once it has lasted block_s, and
/// returns the pair it completes (none for the first block, or after a gap).
template <int Dim>
std::optional<AccelerationPair<Dim>> add_pair_position(AccelerationPairsState<Dim>& s,
                                                       const Eigen::Matrix<double, Dim, 1>& p,
                                                       TimeNs t, double block_s) {
  const auto open_block = [&](bool keep_previous) {
    s.block_open = true;
    s.block_start = t;
    s.force_sum.setZero();
    s.force_moment.setZero();
    s.have_previous = keep_previous;
    s.position_mid = p;
  };
  if (!s.block_open) {
    open_block(false);
    return std::nullopt;
  }
  const double length = seconds(t - s.block_start);
  if (length < block_s) {
    return std::nullopt;
  }
  if (length > kMaxAccelerationBlockFactor * block_s) {
    open_block(false);
    return std::nullopt;
  }
  std::optional<AccelerationPair<Dim>> pair;
  if (s.have_previous) {
    const double t1 = s.previous_length_s;
    const double t2 = length;
    pair.emplace();
    pair->t1 = t1;
    pair->t2 = t2;
    pair->acceleration_side = t1 * (t2 * s.force_sum - s.force_moment) + t2 * s.previous_moment;
    pair->position_side = t1 * (p - s.position_mid) - t2 * (s.position_mid - s.position_start);
  }
  s.previous_length_s = length;
  s.previous_moment = s.force_moment;
  s.position_start = s.position_mid;
  open_block(true);
  return pair;
}

} // namespace fastrack::fusion
