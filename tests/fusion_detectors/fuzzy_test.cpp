// The fuzzy-inference engine: memberships, operators, centroid.
#include <fastrack/fusion/fuzzy.hpp>

#include <gtest/gtest.h>

namespace fastrack::fusion {
namespace {

TEST(FuzzyMembership, TriangleTrapezoidAndShoulders) {
  const auto tri = Membership::triangle(0.0, 1.0, 3.0);
  EXPECT_DOUBLE_EQ(tri(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(tri(0.5), 0.5);
  EXPECT_DOUBLE_EQ(tri(1.0), 1.0);
  EXPECT_DOUBLE_EQ(tri(2.0), 0.5);
  EXPECT_DOUBLE_EQ(tri(3.5), 0.0);
  const auto trap = Membership::trapezoid(0.0, 1.0, 2.0, 4.0);
  EXPECT_DOUBLE_EQ(trap(1.5), 1.0);
  EXPECT_DOUBLE_EQ(trap(3.0), 0.5);
  const auto left = Membership::left_shoulder(1.0, 2.0);
  EXPECT_DOUBLE_EQ(left(-100.0), 1.0);
  EXPECT_DOUBLE_EQ(left(1.5), 0.5);
  EXPECT_DOUBLE_EQ(left(2.5), 0.0);
  const auto right = Membership::right_shoulder(1.0, 2.0);
  EXPECT_DOUBLE_EQ(right(0.5), 0.0);
  EXPECT_DOUBLE_EQ(right(1.5), 0.5);
  EXPECT_DOUBLE_EQ(right(100.0), 1.0);
}

FuzzyEngine tipping(Conjunction c, Implication i) {
  // Two inputs (service, food) on [0, 10]; tip on [0, 30].
  FuzzyEngine e(2, 0.0, 30.0, c, i);
  e.add_input_term(0, Membership::left_shoulder(2.0, 6.0));  // poor
  e.add_input_term(0, Membership::right_shoulder(4.0, 8.0)); // good
  e.add_input_term(1, Membership::left_shoulder(3.0, 6.0));  // bad
  e.add_input_term(1, Membership::right_shoulder(4.0, 7.0)); // tasty
  e.add_output_term(Membership::triangle(0.0, 5.0, 10.0));   // cheap
  e.add_output_term(Membership::triangle(20.0, 25.0, 30.0)); // generous
  e.add_rule({{0, FuzzyRule::kAny, FuzzyRule::kAny, FuzzyRule::kAny}, 0, 1.0});
  e.add_rule({{1, 1, FuzzyRule::kAny, FuzzyRule::kAny}, 1, 1.0});
  return e;
}

TEST(FuzzyEngine, MinAndProductConjunctionAndCentroid) {
  auto e = tipping(Conjunction::Min, Implication::Clip);
  // Only "cheap" fires fully: the centroid of the symmetric triangle is its peak.
  // (the centroid integral runs on a 201-point grid)
  EXPECT_NEAR(e.evaluate({0.0, 0.0, 0, 0}), 5.0, 1e-3);
  // Only "generous" fires fully.
  EXPECT_NEAR(e.evaluate({10.0, 10.0, 0, 0}), 25.0, 1e-3);
  // Service 6.5 → good 0.625; food 5.5 → tasty 0.5: min 0.5, product 0.3125.
  e.fire({6.5, 5.5, 0, 0});
  EXPECT_NEAR(e.last_rule_strength(1), 0.5, 1e-12);
  auto p = tipping(Conjunction::Product, Implication::Scale);
  p.fire({6.5, 5.5, 0, 0});
  EXPECT_NEAR(p.last_rule_strength(1), 0.3125, 1e-12);
  // Both rules at equal strength, symmetric sets: the centroid lies midway.
  auto both = tipping(Conjunction::Min, Implication::Clip);
  // Service 5 → poor 0.25 and good 0.25; food 10 → tasty 1.
  EXPECT_NEAR(both.evaluate({5.0, 10.0, 0, 0}), 15.0, 1e-3);
  EXPECT_NEAR(both.last_rule_strength(0), 0.25, 1e-12);
  EXPECT_NEAR(both.last_rule_strength(1), 0.25, 1e-12);
}

TEST(FuzzyEngine, NoRuleFiringGivesTheMidpoint) {
  FuzzyEngine e(1, 0.0, 1.0);
  e.add_input_term(0, Membership::triangle(0.0, 0.5, 1.0));
  e.add_output_term(Membership::triangle(0.0, 0.2, 0.4));
  e.add_rule({{0, FuzzyRule::kAny, FuzzyRule::kAny, FuzzyRule::kAny}, 0, 1.0});
  EXPECT_DOUBLE_EQ(e.evaluate({5.0, 0, 0, 0}), 0.5);
}

TEST(FuzzyEngine, RejectsUnknownTermsAndOverflow) {
  FuzzyEngine e(1, 0.0, 1.0);
  e.add_input_term(0, Membership::triangle(0.0, 0.5, 1.0));
  e.add_output_term(Membership::triangle(0.0, 0.2, 0.4));
  EXPECT_THROW(e.add_rule({{3, FuzzyRule::kAny, FuzzyRule::kAny, FuzzyRule::kAny}, 0, 1.0}),
               std::invalid_argument);
  EXPECT_THROW(e.add_rule({{0, 0, FuzzyRule::kAny, FuzzyRule::kAny}, 0, 1.0}),
               std::invalid_argument); // input 1 does not exist
  EXPECT_THROW(e.add_rule({{0, FuzzyRule::kAny, FuzzyRule::kAny, FuzzyRule::kAny}, 2, 1.0}),
               std::invalid_argument);
  EXPECT_THROW(e.add_input_term(1, Membership{}), std::invalid_argument);
  for (std::size_t i = 1; i < FuzzyEngine::kMaxTerms; ++i) {
    e.add_input_term(0, Membership::triangle(0.0, 0.5, 1.0));
  }
  EXPECT_THROW(e.add_input_term(0, Membership{}), std::length_error);
}

} // namespace
} // namespace fastrack::fusion
