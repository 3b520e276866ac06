// Visits after a result and at a tolerance's edge: no Blocked for the bolt just
// fastened before the tip has left it, and enable hysteresis at the due bolt.
#include "interlock_fixture.hpp"

#include <functional>

namespace fastrack::interlock::testing {
namespace {

/// Tip `d` metres from bolt b along +x (the sphere's radius is 12 mm).
Vec3 off(const InterlockTest& t, BoltIndex b, double d) {
  return t.bolt_pos(b) + Vec3(d, 0, 0);
}

class VisitTest : public InterlockTest {
public:
  int blocked = 0; ///< Blocked events since the test began
  std::vector<Event> blocked_events;
  void sample(const TrackState& s) {
    track(s);
    for (const Event& e : last) {
      if (e.kind == EventKind::Blocked) {
        ++blocked;
        blocked_events.push_back(e);
      }
    }
  }
  TrackState fastening_at(const Vec3& tip) const {
    TrackState s = at_point(tip);
    s.fastening = true;
    return s;
  }
};

TEST_F(VisitTest, TheEstimateSwingingBackAfterAnOkIsNoBlocked) {
  arm();
  rundown(true); // B1 OK, B2 due; the rundown's vibration still shakes the sensors
  ASSERT_EQ(il.status().due_bolt, idx("B2"));
  // During the motion the tracked tip runs off (200 mm up) and comes back as it ends.
  for (int i = 0; i < 50; ++i) {
    sample(fastening_at(bolt_pos(idx("B1")) + Vec3(0, 0, 0.004 * i)));
  }
  for (int i = 0; i < 30; ++i) { // fastening over, the estimate still out: 300 ms
    sample(at_point(bolt_pos(idx("B1")) + Vec3(0, 0, 0.2 - 0.006 * i)));
  }
  for (int i = 0; i < 20; ++i) {
    sample(at(idx("B1")));
  }
  EXPECT_EQ(blocked, 0);
  EXPECT_FALSE(il.command().enable);

  // The operator really goes and comes back for a second try: blocked, naming B1 and B2.
  leave();
  sample(at(idx("B1")));
  ASSERT_EQ(blocked, 1);
  EXPECT_EQ(blocked_events[0].bolt_at, idx("B1"));
  EXPECT_EQ(blocked_events[0].bolt_due, idx("B2"));
  EXPECT_FALSE(il.command().enable);
}

TEST_F(VisitTest, InvalidSamplesAreNotALeaving) {
  arm();
  rundown(true);
  TrackState lost = away();
  lost.valid = false;
  for (int i = 0; i < 100; ++i) { // a second of no valid estimate
    sample(lost);
  }
  sample(at(idx("B1")));
  EXPECT_EQ(blocked, 0);
}

TEST_F(VisitTest, AnotherBoltRightAfterTheResultIsStillBlocked) {
  arm();
  rundown(true);
  sample(at(idx("B3"))); // B2 is due
  ASSERT_EQ(blocked, 1);
  EXPECT_EQ(blocked_events[0].bolt_at, idx("B3"));
  EXPECT_EQ(blocked_events[0].bolt_due, idx("B2"));
}

TEST_F(VisitTest, AShortExcursionIsNotALeavingButALongOneIs) {
  arm();
  rundown(true);
  leave(400.0); // out of the shape, but not for departure_ms
  sample(at(idx("B1")));
  EXPECT_EQ(blocked, 0);
  leave(650.0);
  sample(at(idx("B1")));
  EXPECT_EQ(blocked, 1);
}

// Issue 12: a visit at a wrong bolt is one Blocked until the tip has left that bolt, whatever
// the samples in between say: invalid ones (an IMU fault, a re-anchor), an estimate swinging
// out and back (the attempt's vibration), or out with fastening motion. Only departure_ms of
// valid, calm samples away is a leaving.
TEST_F(VisitTest, ABlockedVisitIsOneEventUntilTheTipHasLeft) {
  arm();
  rundown(true); // B2 due
  leave();
  sample(at(idx("B4")));
  ASSERT_EQ(blocked, 1);
  TrackState lost = at(idx("B4"));
  lost.valid = false;
  for (int i = 0; i < 30; ++i) { // 300 ms without a valid estimate
    sample(lost);
  }
  sample(at(idx("B4")));
  for (int i = 0; i < 40; ++i) { // the estimate 50 mm out for 400 ms, calm
    sample(at_point(off(*this, idx("B4"), 0.05)));
  }
  sample(at(idx("B4")));
  for (int i = 0; i < 100; ++i) { // out for a second, but shaking: the attempt goes on
    sample(fastening_at(off(*this, idx("B4"), 0.05)));
  }
  sample(at(idx("B4")));
  EXPECT_EQ(blocked, 1) << "one visit";
  EXPECT_EQ(il.status().bolt_at, idx("B4"));
  leave(); // really gone
  sample(at(idx("B4")));
  ASSERT_EQ(blocked, 2);
  EXPECT_EQ(blocked_events[1].bolt_at, idx("B4"));
  EXPECT_EQ(blocked_events[1].bolt_due, idx("B2"));
}

TEST_F(VisitTest, ANokKeepsTheBoltDueAndNothingIsBlocked) {
  arm();
  rundown(false);
  leave();
  sample(at(idx("B1")));
  EXPECT_EQ(blocked, 0);
  EXPECT_TRUE(il.command().enable); // the retry
}

TEST_F(VisitTest, ANewCycleForgetsTheBoltJustFastened) {
  arm();
  rundown(true);
  command(OperatorCommand::CycleStop);
  command(OperatorCommand::CycleStart);
  readback();
  sample(at(idx("B2"))); // B1 is due again; B2 is not: blocked at once
  EXPECT_EQ(blocked, 1);
  sample(at(idx("B1")));
  EXPECT_TRUE(il.command().enable);
}

TEST_F(VisitTest, EnableHoldsOutToTheMarginOnlyOnceGiven) {
  track(away());
  command(OperatorCommand::CycleStart);
  readback();
  // Entering: 12.5 mm is outside the 12 mm sphere, so no enable yet.
  track(at_point(off(*this, idx("B1"), 0.0125)));
  EXPECT_FALSE(il.command().enable);
  track(at_point(off(*this, idx("B1"), 0.0115)));
  ASSERT_TRUE(il.command().enable);
  // A tip wobbling across the boundary: enabled throughout, one Enabled, no Disabled.
  int flips = 0;
  for (int i = 0; i < 40; ++i) {
    track(at_point(off(*this, idx("B1"), i % 2 == 0 ? 0.0125 : 0.0118)));
    flips += count(EventKind::Disabled) + count(EventKind::Enabled);
    EXPECT_TRUE(il.command().enable) << "sample " << i;
  }
  EXPECT_EQ(flips, 0);
  track(at_point(off(*this, idx("B1"), 0.0175)));
  EXPECT_TRUE(il.command().enable);
  // Past 1.5 × 12 mm: off at once, and back in the margin is not enough to enable again.
  track(at_point(off(*this, idx("B1"), 0.0185)));
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::NotAtDueBolt);
  track(at_point(off(*this, idx("B1"), 0.013)));
  EXPECT_FALSE(il.command().enable);
  track(at_point(off(*this, idx("B1"), 0.0119)));
  EXPECT_TRUE(il.command().enable);
}

TEST_F(VisitTest, TheMarginDoesNotCarryOverToTheNextBolt) {
  arm();
  track(at_point(off(*this, idx("B1"), 0.013))); // held by the margin
  ASSERT_TRUE(il.command().enable);
  rundown(true);
  readback(); // B2's Pset
  track(at_point(off(*this, idx("B2"), 0.013)));
  EXPECT_FALSE(il.command().enable); // B2 has to be entered in its own shape
  track(at(idx("B2")));
  EXPECT_TRUE(il.command().enable);
}

TEST(InterlockHysteresis, MarginIsHalfTheSmallestGapAtMost) {
  config::Station s = make_station();
  s.bolts[1].position = {0.030, 0.0, 0.0}; // 30 mm from B1: gap 30 - 12 - 12 = 6 mm
  s.interlock.enable_exit_factor = 2.0;    // asked for 12 mm, gets 3 mm
  InterlockParams p;
  p.config = s.interlock;
  Interlock il(s, p);
  TimeNs now = 1'000'000'000;
  const auto feed = [&](const Vec3& tip) {
    now += kStep;
    TrackState st;
    st.tip = tip;
    st.tool_axis = Vec3(0, 0, 1);
    st.tip_sigma = 0.003;
    st.valid = true;
    il.update_track(st, now, LinkTimes{now, now, now});
    ToolStatus ready;
    ready.t = now;
    ready.ready = true;
    il.update_tool_status(ready);
  };
  feed(Vec3(0, 0.2, 0.1));
  now += kStep;
  il.update_command(OperatorCommand::CycleStart, now);
  PsetReadback r;
  now += kStep;
  r.t = now;
  r.sequence_index = il.command().sequence_index;
  r.pset = il.command().pset;
  r.torque_cnm = il.command().torque_cnm;
  r.pset_active = r.pset;
  r.torque_readback_cnm = r.torque_cnm;
  il.update_pset_readback(r);
  feed(Vec3(-0.005, 0, 0));
  ASSERT_TRUE(il.command().enable);
  feed(Vec3(-0.0145, 0, 0)); // away from B2, within 12 + 3 mm: held (dwell)
  EXPECT_TRUE(il.command().enable);
  feed(Vec3(-0.0155, 0, 0)); // beyond the widened shape: off at once
  EXPECT_FALSE(il.command().enable);
}

} // namespace
} // namespace fastrack::interlock::testing
