// The enabling conditions: all together enable the tool; each one removed on
// its own keeps or turns it disabled, with that condition as the reason.
#include "interlock_fixture.hpp"

#include <functional>

namespace fastrack::interlock::testing {
namespace {

TEST_F(InterlockTest, EnablesAtTheDueBoltWithItsPsetAndTorque) {
  arm();
  const ToolCommand& c = il.command();
  EXPECT_TRUE(c.enable);
  EXPECT_EQ(c.bolt, idx("B1"));
  EXPECT_EQ(c.sequence_index, 0);
  EXPECT_EQ(c.pset, 10);
  EXPECT_EQ(c.torque_cnm, 2026); // 20.255 N·m × 100, rounded
  const Event* e = find(EventKind::Enabled);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->bolt_due, idx("B1"));
  const InterlockStatus s = il.status();
  EXPECT_TRUE(s.cycle_active);
  EXPECT_EQ(s.reason, DisableReason::None);
  EXPECT_EQ(s.retries_left, 2);
}

TEST_F(InterlockTest, AsksForThePsetFirstWithEnableOff) {
  track(away());
  command(OperatorCommand::CycleStart);
  ASSERT_NE(find(EventKind::CycleStarted), nullptr);
  ASSERT_NE(find(EventKind::PsetRequested), nullptr);
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.command().pset, 10);
  EXPECT_EQ(il.command().torque_cnm, 2026);
  track(at(idx("B1")));
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::PsetPending);
  readback();
  EXPECT_NE(find(EventKind::PsetConfirmed), nullptr);
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, ReadbackOfAnOlderRequestDoesNotConfirm) {
  track(away());
  command(OperatorCommand::CycleStart);
  now += kStep;
  PsetReadback r;
  r.t = now;
  r.sequence_index = 1; // not the requested position
  r.pset = il.command().pset;
  r.torque_cnm = il.command().torque_cnm;
  r.pset_active = r.pset;
  r.torque_readback_cnm = r.torque_cnm;
  keep(il.update_pset_readback(r));
  EXPECT_FALSE(il.status().pset_confirmed);
  EXPECT_EQ(count(EventKind::Fault), 0);
  track(at(idx("B1")));
  EXPECT_FALSE(il.command().enable);
}

// Each removal, applied to an enabled tool, and the reason it must report.
struct Removal {
  const char* name;
  std::function<void(InterlockTest&)> apply;
  DisableReason reason;
};

class ConditionRemoved : public InterlockTest, public ::testing::WithParamInterface<int> {};

const std::vector<Removal>& removals() {
  static const std::vector<Removal> r = {
      {"no cycle", [](InterlockTest& t) { t.command(OperatorCommand::CycleStop); },
       DisableReason::NoCycle},
      {"tip outside", // beyond the 12 mm sphere and its 1.5 × enable hysteresis
       [](InterlockTest& t) { t.track(t.at_point(t.bolt_pos(0) + Vec3(0.0185, 0, 0))); },
       DisableReason::NotAtDueBolt},
      {"angle outside",
       [](InterlockTest& t) {
         TrackState s = t.at(0);
         s.tool_axis = tilted(11.0);
         for (int i = 0; i < 11; ++i) { // held for the 100 ms dwell, then off
           t.track(s);
         }
       },
       DisableReason::AngleOutOfTolerance},
      {"ambiguous",
       [](InterlockTest& t) {
         TrackState s = t.at(0);
         s.hypotheses = {{0, 0.7, {}}, {3, 0.3, {}}};
         for (int i = 0; i < 11; ++i) {
           t.track(s);
         }
       },
       DisableReason::Ambiguous},
      {"imu stale",
       [](InterlockTest& t) {
         t.imu_fresh = false;
         for (int i = 0; i < 7; ++i) { // late (a warning) at 60 ms, the fault at 70 ms
           t.track(t.at(0));
         }
       },
       DisableReason::Fault},
      {"balancer stale",
       [](InterlockTest& t) {
         t.balancer_fresh = false;
         for (int i = 0; i < 12; ++i) {
           t.track(t.at(0));
         }
       },
       DisableReason::Fault},
      {"tool link stale",
       [](InterlockTest& t) {
         t.tick(510'000'000); // a warning
         t.tick(kStep);       // the fault
       },
       DisableReason::Fault},
      {"tool not ready",
       [](InterlockTest& t) {
         t.tool_ready = false;
         t.status();
       },
       DisableReason::ToolNotReady},
      {"pset active changed",
       [](InterlockTest& t) {
         t.pset_active = 99;
         t.status();
       },
       DisableReason::Fault},
      {"tracker invalid",
       [](InterlockTest& t) {
         TrackState s = t.at(0);
         s.valid = false;
         t.track(s);
       },
       DisableReason::Fault},
      {"tracker diverged",
       [](InterlockTest& t) {
         TrackState s = t.at(0);
         s.tip_sigma = 0.05;
         t.track(s);
       },
       DisableReason::Fault},
      {"modbus error",
       [](InterlockTest& t) {
         t.now += kStep;
         t.keep(t.il.update_tool_error(t.now, 110));
       },
       DisableReason::Fault},
      {"alarm",
       [](InterlockTest& t) {
         t.tool_running = false;
         t.now += 1'000'000'000;
         // RUNNING while enabled is a rundown, so make the alarm the tool's own: a
         // result with no enable since the last one.
         t.result(true);
         t.track(t.at(1)); // calm sample, now at B2
         t.result(true);   // nobody enabled B2: RunningDisabled
       },
       DisableReason::Alarm},
  };
  return r;
}

TEST_P(ConditionRemoved, DisablesWithThatReason) {
  const Removal& r = removals()[static_cast<std::size_t>(GetParam())];
  SCOPED_TRACE(r.name);
  arm();
  r.apply(*this);
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, r.reason) << to_string(il.status().reason);
  if (r.reason != DisableReason::Alarm) {
    const auto disabled = std::count_if(
        last.begin(), last.end(), [](const Event& e) { return e.kind == EventKind::Disabled; });
    EXPECT_EQ(disabled, 1);
  }
}

INSTANTIATE_TEST_SUITE_P(EachCondition, ConditionRemoved,
                         ::testing::Range(0, static_cast<int>(removals().size())),
                         [](const ::testing::TestParamInfo<int>& i) {
                           std::string n = removals()[static_cast<std::size_t>(i.param)].name;
                           std::replace(n.begin(), n.end(), ' ', '_');
                           return n;
                         });

TEST_F(InterlockTest, NeverEnablesWithoutACycle) {
  track(away());
  readback();
  for (int i = 0; i < 5; ++i) {
    track(at(idx("B1")));
  }
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::NoCycle);
  EXPECT_EQ(count(EventKind::Enabled), 0);
}

TEST_F(InterlockTest, NeverEnablesWhileTheImuIsStale) {
  imu_fresh = false;
  track(away());
  command(OperatorCommand::CycleStart);
  readback();
  for (int i = 0; i < 8; ++i) {
    track(at(idx("B1")));
  }
  EXPECT_FALSE(il.command().enable);
  EXPECT_TRUE(has_fault(FaultKind::ImuStale));
}

TEST_F(InterlockTest, ReenablesWhenTheTipComesBack) {
  arm();
  track(away());
  EXPECT_FALSE(il.command().enable);
  const Event* d = find(EventKind::Disabled);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->reason, DisableReason::NotAtDueBolt);
  track(at(idx("B1")));
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, AngleLimitIsTheBoltsAngleTolerance) {
  arm();
  TrackState s = at(idx("B1"));
  s.tool_axis = tilted(9.5);
  track(s);
  EXPECT_TRUE(il.command().enable);
  s.tool_axis = tilted(10.5);
  track(s);
  EXPECT_TRUE(il.command().enable); // enabled already: held for the dwell
  for (int i = 0; i < 10; ++i) {
    track(s);
  }
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::AngleOutOfTolerance);
  s.tool_axis = -1.0 * tilted(0.0); // pointing away from the bolt
  track(s);
  EXPECT_FALSE(il.command().enable);
}

TEST_F(InterlockTest, HypothesesAllAtTheDueBoltAreUnambiguous) {
  arm();
  TrackState s = at(idx("B1"));
  s.hypotheses = {{idx("B1"), 0.6, {}}, {idx("B1"), 0.4, {}}};
  track(s);
  EXPECT_TRUE(il.command().enable);
  // One live hypothesis elsewhere: disabled (once enabled, after the dwell).
  s.hypotheses = {{idx("B1"), 0.6, {}}, {idx("B4"), 0.4, {}}};
  for (int i = 0; i < 11; ++i) {
    track(s);
  }
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::Ambiguous);
  // One hypothesis with the tip at no bolt: also ambiguous.
  s.hypotheses = {{idx("B1"), 0.6, {}}, {kNoBolt, 0.4, {}}};
  track(s);
  EXPECT_FALSE(il.command().enable);
  // A dead hypothesis (weight below the live threshold) does not count.
  s.hypotheses = {{idx("B1"), 0.9999, {}}, {idx("B4"), 0.0001, {}}};
  track(s);
  EXPECT_TRUE(il.command().enable);
  // All live hypotheses agree, but on another bolt: not the due one.
  s.hypotheses = {{idx("B2"), 1.0, {}}};
  for (int i = 0; i < 11; ++i) {
    track(s);
  }
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::Ambiguous);
}

TEST_F(InterlockTest, ConfidenceIsTheLiveWeightAtTheDueBolt) {
  arm();
  TrackState s = at(idx("B1"));
  s.hypotheses = {{idx("B1"), 0.9995, {}}, {idx("B4"), 0.0005, {}}}; // B4's is dead
  track(s);
  EXPECT_TRUE(il.command().enable);
  tool_running = true;
  status();
  ASSERT_NE(find(EventKind::RundownStarted), nullptr);
  EXPECT_NEAR(find(EventKind::RundownStarted)->confidence, 0.9995, 1e-12);
}

TEST(InterlockConstruction, RejectsASequenceWithAnUnknownBolt) {
  config::Station s = make_station();
  s.sequence.push_back("B9");
  EXPECT_THROW(Interlock{s}, std::invalid_argument);
}

} // namespace
} // namespace fastrack::interlock::testing
