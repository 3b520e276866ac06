// The motion segments' analytic derivatives against numerical ones, and the
// rigid-body kinematics of inertial_truth().
#include <fastrack/sim/motion_segment.hpp>
#include <fastrack/sim/tool_motion.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

namespace fastrack::sim {
namespace {

Eigen::Vector3d body_rate(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double dt) {
  Eigen::Quaterniond d = a.conjugate() * b;
  if (d.w() < 0) {
    d.coeffs() = -d.coeffs();
  }
  const Eigen::AngleAxisd aa(d);
  return aa.angle() * aa.axis() / dt;
}

/// Central differences of p, v and q must match the analytic v, a and w; of w, dw.
void expect_consistent(const MotionSegment& seg) {
  const double h = 1e-5;
  for (int i = 1; i < 40; ++i) {
    const double t = seg.duration() * i / 40.0;
    const ToolMotion m = seg.at(t);
    const ToolMotion lo = seg.at(t - h);
    const ToolMotion hi = seg.at(t + h);
    EXPECT_LT(((hi.p - lo.p) / (2 * h) - m.v).norm(), 1e-6) << "t=" << t;
    EXPECT_LT(((hi.v - lo.v) / (2 * h) - m.a).norm(), 1e-5) << "t=" << t;
    EXPECT_LT((body_rate(lo.q, hi.q, 2 * h) - m.w).norm(), 1e-6) << "t=" << t;
    EXPECT_LT(((hi.w - lo.w) / (2 * h) - m.dw).norm(), 1e-4) << "t=" << t;
  }
}

TEST(MinJerk, RestToRest) {
  const Profile a = min_jerk(0.0, 2.0);
  const Profile b = min_jerk(2.0, 2.0);
  const Profile mid = min_jerk(1.0, 2.0);
  EXPECT_DOUBLE_EQ(a.s, 0.0);
  EXPECT_DOUBLE_EQ(b.s, 1.0);
  EXPECT_DOUBLE_EQ(a.ds, 0.0);
  EXPECT_DOUBLE_EQ(b.ds, 0.0);
  EXPECT_DOUBLE_EQ(b.dds, 0.0);
  EXPECT_DOUBLE_EQ(mid.s, 0.5);
  EXPECT_DOUBLE_EQ(mid.ds, 1.875 / 2.0); // peak speed 1.875/T
}

TEST(MoveSegment, DerivativesMatchAndEndsAtRest) {
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(-1.9, Eigen::Vector3d(0, 1, -1).normalized()));
  const MoveSegment seg({0.1, -0.2, 0.3}, q0, {-0.4, 0.25, 0.1}, q1, 1.7, 0.05);
  expect_consistent(seg);
  const ToolMotion end = seg.end();
  EXPECT_LT((end.p - Eigen::Vector3d(-0.4, 0.25, 0.1)).norm(), 1e-12);
  EXPECT_LT(end.q.angularDistance(q1), 1e-9);
  EXPECT_LT(end.v.norm() + end.w.norm(), 1e-12);
}

TEST(SpinSegment, TurnsAboutTheWireWithThePointStill) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  const SpinSegment seg({0.0, -0.3, 0.2}, Eigen::Quaterniond::Identity(), axis,
                        3.0 * std::numbers::pi, 4.0);
  expect_consistent(seg);
  const ToolMotion mid = seg.at(2.0);
  EXPECT_LT(mid.v.norm(), 1e-15);
  // The body rate seen in the fixed frame lies along the wire.
  const Eigen::Vector3d w_fixed = mid.q * mid.w;
  EXPECT_LT((w_fixed.normalized() - axis).norm(), 1e-12);
  EXPECT_NEAR(w_fixed.norm(), 1.875 * 3.0 * std::numbers::pi / 4.0, 1e-9);
}

TEST(PivotSegment, TurnsAboutTheCupWithTheTipStill) {
  const Eigen::Vector3d cup(-0.40, -0.34, 0.0);
  const Eigen::Vector3d lever(0.160, 0.0, -0.040); // tracked point -> tip, tool frame
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  const double tilt = 25.0 * std::numbers::pi / 180.0;
  const PivotSegment seg(cup, cup - q0 * lever, q0, Eigen::Vector3d::UnitX(), tilt, 4.0);
  expect_consistent(seg);
  double widest = 0.0;
  for (int i = 0; i <= 400; ++i) {
    const ToolMotion m = seg.at(0.01 * i);
    EXPECT_LT((m.p + m.q * lever - cup).norm(), 1e-12); // the tip stays in the cup
    widest = std::max(widest, m.q.angularDistance(q0));
  }
  EXPECT_NEAR(widest, tilt, 1e-4); // out to ±tilt
  const ToolMotion end = seg.end();
  EXPECT_LT(end.q.angularDistance(q0), 1e-12);
  EXPECT_LT(end.v.norm() + end.w.norm(), 1e-12);
}

TEST(ShakeSegment, LowFrequencyLargeAccelerationFadedAtBothEnds) {
  ShakeShape shape;
  shape.phase = {0.4, 1.1, 2.0};
  shape.wobble_axis = Eigen::Vector3d(1, 1, 0).normalized();
  const ShakeSegment seg({0, 0, 0.3}, Eigen::Quaterniond::Identity(), shape, 3.0);
  expect_consistent(seg);
  const ToolMotion start = seg.at(0.0);
  const ToolMotion end = seg.end();
  EXPECT_LT(start.a.norm() + start.dw.norm() + end.a.norm() + end.dw.norm(), 1e-9);
  double peak = 0;
  for (int i = 0; i < 3000; ++i) {
    peak = std::max(peak, seg.at(i * 1e-3).a.norm());
  }
  EXPECT_GT(peak, 15.0); // hand shaking: high magnitude (Fig. 5-5 c)
}

TEST(InertialTruth, AtRestMeasuresGravityInTheImuFrame) {
  ToolMotion m;
  m.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()));
  ImuMount mount;
  mount.imu_to_tool =
      Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()));
  mount.lever_arm = {0.05, 0.0, -0.02};
  const InertialTruth t = inertial_truth(m, mount, 9.8036);
  EXPECT_NEAR(t.specific_force.norm(), 9.8036, 1e-12);
  const Eigen::Vector3d up_in_fixed = t.orientation * t.specific_force;
  EXPECT_LT((up_in_fixed - Eigen::Vector3d(0, 0, 9.8036)).norm(), 1e-12);
  EXPECT_LT(t.rate.norm(), 1e-15);
}

TEST(InertialTruth, CentripetalAccelerationAtTheLeverArm) {
  // Turning at 2 rad/s about tool z with the IMU 0.1 m out along tool x: the IMU
  // feels ω²r = 0.4 m/s² towards the axis, plus gravity; the gyro reads 2 rad/s.
  ToolMotion m;
  m.w = {0, 0, 2.0};
  ImuMount mount;
  mount.lever_arm = {0.1, 0, 0};
  const InertialTruth t = inertial_truth(m, mount, 9.81);
  EXPECT_NEAR(t.specific_force.x(), -0.4, 1e-12);
  EXPECT_NEAR(t.specific_force.z(), 9.81, 1e-12);
  EXPECT_NEAR(t.rate.z(), 2.0, 1e-15);
  // Angular acceleration adds ẇ×r (tangential).
  m.dw = {0, 0, 3.0};
  EXPECT_NEAR(inertial_truth(m, mount, 9.81).specific_force.y(), 0.3, 1e-12);
}

} // namespace
} // namespace fastrack::sim
