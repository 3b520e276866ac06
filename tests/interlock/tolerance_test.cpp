// The tolerance shapes on their own: sphere, cylinder along the bolt axis, the angle cone.
#include "interlock_fixture.hpp"

#include <fastrack/interlock/tolerance.hpp>

namespace fastrack::interlock::testing {
namespace {

config::Bolt bolt_with(config::Tolerance tol) {
  config::Bolt b;
  b.id = "B";
  b.position = {0.1, 0.2, 0.3};
  b.axis = {0.0, 1.0, 0.0}; // along +y
  b.tolerance = tol;
  b.torque_nm = 12.345;
  return b;
}

TEST(Tolerance, SphereIsADistanceFromTheBolt) {
  const BoltTarget t = make_target(bolt_with({config::ToleranceShape::Sphere, 0.012, 0.0, 10.0}));
  const Vec3 b = t.position;
  EXPECT_TRUE(tip_inside(t, b));
  EXPECT_TRUE(tip_inside(t, b + Vec3(0.0069, 0.0069, 0.0069))); // 11.95 mm
  EXPECT_FALSE(tip_inside(t, b + Vec3(0.007, 0.007, 0.007)));   // 12.12 mm
  EXPECT_FALSE(tip_inside(t, b + Vec3(0, 0.015, 0)));           // along the axis too
  EXPECT_TRUE(tip_inside(t, b + Vec3(0, 0.0145, 0), 0.003));    // with a margin
  EXPECT_EQ(t.torque_cnm, 1235);                                // 12.345 N·m, rounded to 0.01
}

TEST(Tolerance, CylinderSeparatesRadialAndAxial) {
  const BoltTarget t =
      make_target(bolt_with({config::ToleranceShape::Cylinder, 0.005, 0.020, 10.0}));
  const Vec3 b = t.position;
  // 15 mm along the bolt axis: inside the cylinder (a 12 mm sphere would not hold it).
  EXPECT_TRUE(tip_inside(t, b + Vec3(0, 0.015, 0)));
  EXPECT_TRUE(tip_inside(t, b + Vec3(0, -0.0199, 0)));
  EXPECT_FALSE(tip_inside(t, b + Vec3(0, 0.021, 0)));
  // Radial 6 mm: outside, however close axially.
  EXPECT_FALSE(tip_inside(t, b + Vec3(0.006, 0, 0)));
  EXPECT_TRUE(tip_inside(t, b + Vec3(0.003, 0.01, 0.0035))); // radial 4.6 mm
  EXPECT_FALSE(tip_inside(t, b + Vec3(0.004, 0.01, 0.004))); // radial 5.7 mm
}

TEST(Tolerance, AngleConeAroundTheBoltAxis) {
  const BoltTarget t = make_target(bolt_with({config::ToleranceShape::Sphere, 0.012, 0.0, 10.0}));
  const auto around_y = [](double deg) {
    const double a = deg * std::numbers::pi / 180.0;
    return Vec3(std::sin(a), std::cos(a), 0.0);
  };
  EXPECT_TRUE(axis_within(t, around_y(0.0)));
  EXPECT_TRUE(axis_within(t, around_y(9.9)));
  EXPECT_FALSE(axis_within(t, around_y(10.1)));
  EXPECT_TRUE(axis_within(t, 3.0 * around_y(5.0))); // length does not matter
  EXPECT_FALSE(axis_within(t, -1.0 * around_y(0.0)));
  EXPECT_FALSE(axis_within(t, Vec3{}));
}

// The same tip, the same sequence: only the shape decides.
TEST_F(InterlockTest, CylinderBoltEnablesWhereASphereWouldNot) {
  // Beyond the sphere's 12 mm and its 1.5 × 12 mm enable hysteresis; inside the cylinder.
  const Vec3 above = bolt_pos(0) + Vec3(0, 0, 0.019);
  arm();
  track(at_point(above));
  EXPECT_FALSE(il.command().enable); // sphere, r = 12 mm

  config::Station s = make_station();
  s.bolts[0].tolerance = {config::ToleranceShape::Cylinder, 0.004, 0.020, 10.0};
  Interlock cyl{s};
  const TimeNs t0 = now + kStep;
  const LinkTimes fresh{t0, t0, t0};
  ToolStatus ready;
  ready.t = t0;
  ready.ready = true;
  (void)cyl.update_tool_status(ready);
  (void)cyl.update_command(OperatorCommand::CycleStart, t0);
  PsetReadback r{t0,
                 0,
                 cyl.command().pset,
                 cyl.command().torque_cnm,
                 cyl.command().pset,
                 cyl.command().torque_cnm};
  (void)cyl.update_pset_readback(r);
  (void)cyl.update_track(at_point(above), t0, fresh);
  EXPECT_TRUE(cyl.command().enable);
  (void)cyl.update_track(at_point(bolt_pos(0) + Vec3(0.0065, 0, 0)), t0, fresh);
  EXPECT_FALSE(cyl.command().enable); // 6.5 mm radial > 1.5 × 4 mm (the enable hysteresis)
  EXPECT_EQ(cyl.status().reason, DisableReason::NotAtDueBolt);
}

} // namespace
} // namespace fastrack::interlock::testing
