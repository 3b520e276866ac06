// Pieces of the operator's motion, each an analytic function of time with exact
// first and second derivatives (so the simulated IMU is the derivative of the
// truth, not an approximation of it).
#pragma once

#include <fastrack/sim/tool_motion.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>

namespace fastrack::sim {

/// Minimum-jerk timing s(τ) = 10u³ − 15u⁴ + 6u⁵, u = τ/T (Flash & Hogan 1985):
/// zero velocity and acceleration at both ends.
struct Profile {
  double s = 0.0;
  double ds = 0.0;
  double dds = 0.0;
};
Profile min_jerk(double tau, double duration);

class MotionSegment {
public:
  virtual ~MotionSegment() = default;
  double duration() const { return duration_; }
  /// State at local time tau in [0, duration()] (clamped).
  virtual ToolMotion at(double tau) const = 0;
  ToolMotion end() const { return at(duration_); }

protected:
  explicit MotionSegment(double duration);

private:
  double duration_;
};

/// [offset, offset + duration] of another segment, shared with the other slices of it:
/// one motion labelled in parts (e.g. a sway with the motor started partway through).
class SliceSegment final : public MotionSegment {
public:
  SliceSegment(std::shared_ptr<const MotionSegment> whole, double offset, double duration);
  ToolMotion at(double tau) const override;

private:
  std::shared_ptr<const MotionSegment> whole_;
  double offset_;
};

/// The tool held still.
class HoldSegment final : public MotionSegment {
public:
  HoldSegment(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, double duration);
  ToolMotion at(double tau) const override;

private:
  Eigen::Vector3d p_;
  Eigen::Quaterniond q_;
};

/// Rest-to-rest move: the tracked point on a straight line (optionally lifted by
/// an arch 4·h·s(1−s) along fixed Z), the orientation by slerp, both with
/// minimum-jerk timing.
class MoveSegment final : public MotionSegment {
public:
  MoveSegment(const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0, const Eigen::Vector3d& p1,
              const Eigen::Quaterniond& q1, double duration, double arch_height = 0.0);
  ToolMotion at(double tau) const override;

private:
  Eigen::Vector3d p0_;
  Eigen::Vector3d delta_;
  Eigen::Quaterniond q0_;
  Eigen::Vector3d rotation_; ///< body-frame rotation vector from q0 to q1
  double arch_;
};

/// The tool turning on the balancer wire: the tracked point still, the tool
/// rotating by `angle` about the fixed-frame axis `axis` through it.
class SpinSegment final : public MotionSegment {
public:
  SpinSegment(const Eigen::Vector3d& p, const Eigen::Quaterniond& q0, const Eigen::Vector3d& axis,
              double angle, double duration);
  ToolMotion at(double tau) const override;

private:
  Eigen::Vector3d p_;
  Eigen::Quaterniond q0_;
  Eigen::Vector3d axis_;
  double angle_;
};

/// Pivot calibration: the tip resting in a cup at `cup`, the tool tilted about the
/// fixed-frame axis `axis` through it, φ(τ) = A·sin(2π s(τ)) (out to +A, back through 0
/// to −A, and home, at rest at both ends; s the minimum-jerk timing).
class PivotSegment final : public MotionSegment {
public:
  PivotSegment(const Eigen::Vector3d& cup, const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0,
               const Eigen::Vector3d& axis, double amplitude, double duration);
  ToolMotion at(double tau) const override;

private:
  Eigen::Vector3d cup_;
  Eigen::Vector3d arm_; ///< p0 − cup: the tracked point from the cup, fixed frame
  Eigen::Quaterniond q0_;
  Eigen::Vector3d axis_;
  double amplitude_;
};

/// Hand shaking (thesis Fig. 5-5 c): low-frequency, large oscillation of the
/// real pose, faded in and out by sin⁴(πτ/T) so acceleration stays continuous.
struct ShakeShape {
  double frequency_hz = 4.0;
  Eigen::Vector3d amplitude{0.03, 0.02, 0.015}; ///< m, per fixed axis
  Eigen::Vector3d frequency_ratio{1.0, 1.23, 0.87};
  Eigen::Vector3d phase{0.0, 0.0, 0.0};       ///< rad
  Eigen::Vector3d wobble_axis{1.0, 0.0, 0.0}; ///< unit, tool frame
  double wobble_angle = 0.12;                 ///< rad, amplitude
  double wobble_ratio = 0.8;                  ///< wobble frequency / frequency_hz
  /// > 0: the motion fades in and out over this long at each end (sin⁴), s; 0: over
  /// the whole duration (a shake that builds up and dies away).
  double fade_s = 0.0;
};

class ShakeSegment final : public MotionSegment {
public:
  ShakeSegment(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const ShakeShape& shape,
               double duration);
  ToolMotion at(double tau) const override;

private:
  Eigen::Vector3d p_;
  Eigen::Quaterniond q_;
  ShakeShape shape_;
};

} // namespace fastrack::sim
