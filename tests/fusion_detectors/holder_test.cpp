// §4.4.2: tool in its holder, (4-29), (4-30).
#include <fastrack/core/units.hpp>
#include <fastrack/fusion/detectors/holder_detector.hpp>

#include <gtest/gtest.h>

#include <numbers>

namespace fastrack::fusion {
namespace {

constexpr double kG = 9.8036;

HolderModel tilted_holder() {
  HolderModel h;
  h.tip = {0.30, -0.20, 0.15};
  h.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(60 * kRadPerDeg, Eigen::Vector3d::UnitY()));
  return h;
}

Eigen::Vector3d specific_force(const Eigen::Quaterniond& tool_to_fixed) {
  return tool_to_fixed.conjugate() * Eigen::Vector3d(0, 0, kG);
}

TEST(HolderDetector, SeatedToolGivesTiltTurnAndPosition) {
  const HolderModel h = tilted_holder();
  const Eigen::Vector3d tip_offset(0.165, 0.0, 0.02);
  HolderDetector det(h, tip_offset);
  EXPECT_NEAR(det.cos_theta(), std::cos(60 * kRadPerDeg), 1e-12);
  for (double phi_deg : {-8.0, 0.0, 5.0, 12.0}) {
    const Eigen::Quaterniond truth =
        h.orientation * Eigen::AngleAxisd(phi_deg * kRadPerDeg, Eigen::Vector3d::UnitZ());
    const HolderResult r =
        det.evaluate(true, specific_force(truth), Eigen::Quaterniond::Identity());
    ASSERT_TRUE(r.in_holder) << phi_deg;
    EXPECT_NEAR(r.phi, phi_deg * kRadPerDeg, 1e-9);
    EXPECT_NEAR(r.orientation.angularDistance(truth), 0.0, 1e-9);
    EXPECT_LT((r.position + truth * tip_offset - h.tip).norm(), 1e-12);
  }
}

TEST(HolderDetector, Eq429MatchesThesisFormWhenGravityLiesInTheToolXZPlane) {
  const HolderModel h = tilted_holder(); // seated: gravity in the tool's x-z plane
  HolderDetector det(h, Eigen::Vector3d(0.165, 0, 0));
  const double phi = 7.0 * kRadPerDeg;
  const Eigen::Vector3d a =
      specific_force(h.orientation * Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()));
  const HolderResult r = det.evaluate(true, a, Eigen::Quaterniond::Identity());
  ASSERT_TRUE(r.in_holder);
  // φ = atan(−Āy/Āx) (4-29), here with h_x < 0 so shifted by π.
  const double thesis = std::atan(-a.y() / a.x());
  EXPECT_NEAR(std::remainder(r.phi - thesis, std::numbers::pi), 0.0, 1e-9);
}

TEST(HolderDetector, NotWhenMovingAtAnotherTiltOrTurnedTooFar) {
  const HolderModel h = tilted_holder();
  HolderDetector det(h, Eigen::Vector3d(0.165, 0, 0));
  const Eigen::Vector3d seated = specific_force(h.orientation);
  EXPECT_FALSE(det.evaluate(false, seated, Eigen::Quaterniond::Identity()).in_holder);
  const Eigen::Quaterniond upright = Eigen::Quaterniond::Identity();
  EXPECT_FALSE(det.evaluate(true, specific_force(upright), upright).in_holder);
  const Eigen::Quaterniond other_tilt(Eigen::AngleAxisd(40 * kRadPerDeg, Eigen::Vector3d::UnitY()));
  EXPECT_FALSE(det.evaluate(true, specific_force(other_tilt), upright).in_holder);
  // Same tilt, but turned 90° about its own axis: lying somewhere else, not seated.
  const Eigen::Quaterniond turned =
      h.orientation * Eigen::AngleAxisd(90 * kRadPerDeg, Eigen::Vector3d::UnitZ());
  EXPECT_FALSE(det.evaluate(true, specific_force(turned), upright).in_holder);
}

TEST(HolderDetector, UprightHolderKeepsTheTrackersTurn) {
  HolderModel h;
  h.tip = {0.1, 0.1, 0.1};
  HolderDetector det(h, Eigen::Vector3d(0.165, 0, 0));
  const Eigen::Quaterniond current(Eigen::AngleAxisd(10 * kRadPerDeg, Eigen::Vector3d::UnitZ()));
  const HolderResult r = det.evaluate(true, Eigen::Vector3d(0, 0, kG), current);
  ASSERT_TRUE(r.in_holder);
  EXPECT_NEAR(r.phi, 10 * kRadPerDeg, 1e-9);
}

} // namespace
} // namespace fastrack::fusion
