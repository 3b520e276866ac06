// Quaternion utilities: the strapdown step, the tilt start, BROAD's error split
// and the orientation at a bolt (5-19).
#include <fastrack/core/units.hpp>
#include <fastrack/fusion/quaternion.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fastrack::fusion {
namespace {

TEST(Quaternion, IntegratingAConstantRateGivesTheAxisAngleRotation) {
  const Eigen::Vector3d omega(0.3, -0.2, 0.9);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int i = 0; i < 1000; ++i) {
    q = integrate_body_rate(q, omega, 0.002);
  }
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(omega.norm() * 2.0, omega.normalized()));
  EXPECT_LT(q.angularDistance(expected), 1e-9);
  EXPECT_NEAR(q.norm(), 1.0, 1e-12);
}

TEST(Quaternion, TiltAndYawPutsTheMeasuredForceOnTheVertical) {
  const Eigen::Quaterniond truth = Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d force = truth.conjugate() * Eigen::Vector3d(0, 0, 9.81);
  const Eigen::Quaterniond q = tilt_and_yaw(force, 1.2);
  EXPECT_LT((q * force - Eigen::Vector3d(0, 0, 9.81)).norm(), 1e-9);
  EXPECT_LT(q.angularDistance(truth), 1e-9);
}

TEST(Quaternion, ErrorAboutTheVerticalIsHeadingOnly) {
  const Eigen::Quaterniond ref = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()) *
                                 Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond est = Eigen::AngleAxisd(4 * kRadPerDeg, Eigen::Vector3d::UnitZ()) * ref;
  const OrientationError e = orientation_error(est, ref);
  EXPECT_NEAR(e.total, 4 * kRadPerDeg, 1e-9);
  EXPECT_NEAR(e.heading, 4 * kRadPerDeg, 1e-9);
  EXPECT_NEAR(e.inclination, 0.0, 1e-7);
}

TEST(Quaternion, ErrorAboutAHorizontalAxisIsInclinationOnly) {
  const Eigen::Quaterniond ref(Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond est = Eigen::AngleAxisd(3 * kRadPerDeg, Eigen::Vector3d::UnitX()) * ref;
  const OrientationError e = orientation_error(est, ref);
  EXPECT_NEAR(e.total, 3 * kRadPerDeg, 1e-9);
  EXPECT_NEAR(e.heading, 0.0, 1e-9);
  EXPECT_NEAR(e.inclination, 3 * kRadPerDeg, 1e-9);
  // The sign of the quaternion does not matter.
  const Eigen::Quaterniond neg(-est.w(), -est.x(), -est.y(), -est.z());
  EXPECT_NEAR(orientation_error(neg, ref).total, 3 * kRadPerDeg, 1e-9);
}

TEST(Quaternion, OrientationAtABoltRecoversTheToolPose) {
  const Eigen::Quaterniond truth = Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d tip_offset(0.165, 0.0, -0.04);
  const Eigen::Vector3d bolt(-0.4, -0.34, 0.0);
  const Eigen::Vector3d axis = truth * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d tracked = bolt - truth * tip_offset;
  const Eigen::Quaterniond q =
      orientation_at_bolt(tracked, bolt, axis, tip_offset, Eigen::Quaterniond::Identity());
  EXPECT_LT(q.angularDistance(truth), 1e-9);
  // A tracked point 5 mm off still gives an orthonormal pose with z on the bolt axis.
  const Eigen::Quaterniond q2 =
      orientation_at_bolt(tracked + Eigen::Vector3d(0.005, 0, 0), bolt, axis, tip_offset,
                          Eigen::Quaterniond::Identity());
  EXPECT_LT((q2 * Eigen::Vector3d::UnitZ() - axis).norm(), 1e-9);
  EXPECT_LT(q2.angularDistance(truth), 3 * kRadPerDeg);
}

} // namespace
} // namespace fastrack::fusion
