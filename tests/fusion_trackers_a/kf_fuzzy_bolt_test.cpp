// Rules 5-8..5-11: the gate, Bolt_Output_1, the last unfastened bolt, Bolt_Output_2
// and the path-consistency revision.
#include <fastrack/fusion/trackers/tracker_kf_fuzzy_bolt.hpp>

#include <gtest/gtest.h>

namespace fastrack::fusion {
namespace {

StationModel pair_station() {
  StationModel s;
  s.tip_offset = {0.165, 0.0, 0.0};
  s.position_max_error = 0.007;
  BoltModel a;
  a.position = {0.0, 0.0, 0.0};
  BoltModel b;
  b.position = {0.0, 0.04, 0.0}; // 40 mm apart: both within the gate from one P
  BoltModel far;
  far.position = {1.0, 1.0, 0.0};
  s.bolts = {a, b, far};
  return s;
}

const Eigen::Vector3d kP(-0.165, 0.02, 0.0); // equidistant (≈0.166 m) from both

TEST(KfFuzzyBolts, GateAloneWhenOneBoltFits) {
  const StationModel s = pair_station();
  KfFuzzyBoltIdentifier id(s, {});
  const Eigen::Vector3d p(0.835, 1.0, 0.0); // 0.165 from `far` only
  const BoltDecision d =
      id.identify(p, p + Eigen::Vector3d(0.165, 0, 0), 5.0, {false, false, false});
  EXPECT_EQ(d.bolt, 2);
  EXPECT_EQ(d.rule, BoltRule::Gate);
  const BoltDecision none =
      id.identify(Eigen::Vector3d(5, 5, 5), Eigen::Vector3d(5, 5, 5), 5.0, {});
  EXPECT_EQ(none.bolt, kNoBolt);
  EXPECT_TRUE(none.candidates.empty());
}

TEST(KfFuzzyBolts, Output1PicksTheNearestTipWhenTheRunTimeIsShort) {
  const StationModel s = pair_station();
  KfFuzzyBoltIdentifier id(s, {});
  const BoltDecision d =
      id.identify(kP, Eigen::Vector3d(0.0, 0.035, 0.0), 5.0, {false, false, false});
  EXPECT_EQ(d.candidates.size(), 2u);
  EXPECT_EQ(d.bolt, 1);
  EXPECT_EQ(d.rule, BoltRule::Output1);
  EXPECT_FALSE(d.provisional);
}

TEST(KfFuzzyBolts, LongRunTimeTiesThenTheLastUnfastenedBoltWins) {
  const StationModel s = pair_station();
  KfFuzzyBoltIdentifier id(s, {});
  // After a long run the tip estimate is worth little: both bolts tie at μ_runtime.
  const double runtime = 250.0;
  const BoltDecision d =
      id.identify(kP, Eigen::Vector3d(0.0, 0.005, 0.0), runtime, {false, true, false});
  EXPECT_EQ(d.bolt, 0);
  EXPECT_EQ(d.rule, BoltRule::LastUnfastened);
}

TEST(KfFuzzyBolts, TieWithSeveralOpenBoltsIsProvisionalAndRevisedByThePath) {
  const StationModel s = pair_station();
  KfFuzzyBoltIdentifier id(s, {});
  const BoltDecision d =
      id.identify(kP, Eigen::Vector3d(0.0, 0.005, 0.0), 400.0, {false, false, false});
  EXPECT_TRUE(d.provisional);
  EXPECT_EQ(d.rule, BoltRule::Output2);
  ASSERT_EQ(d.tied.size(), 2u);
  EXPECT_EQ(d.bolt, 0); // the tip estimate is nearer bolt 0
  // The next bolt is `far`; the tip travelled by far − bolt 1 (plus a small error).
  const Eigen::Vector3d travel =
      s.bolts[2].position - s.bolts[1].position + Eigen::Vector3d(0.004, -0.003, 0);
  EXPECT_EQ(id.resolve_previous(d.tied, 2, travel), 1);
}

} // namespace
} // namespace fastrack::fusion
