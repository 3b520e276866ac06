// The sequence: Blocked at other bolts, rundowns not cut, OK advances, NOK
// retries then an alarm, cycle start and end, resume.
#include "interlock_fixture.hpp"

namespace fastrack::interlock::testing {
namespace {

TEST_F(InterlockTest, OutOfSequenceBoltIsBlockedOncePerVisit) {
  track(away());
  command(OperatorCommand::CycleStart);
  readback();
  track(at(idx("B3"))); // not yet due
  ASSERT_EQ(count(EventKind::Blocked), 1);
  const Event* b = find(EventKind::Blocked);
  EXPECT_EQ(b->bolt_at, idx("B3"));
  EXPECT_EQ(b->bolt_due, idx("B1"));
  EXPECT_EQ(b->sequence_index, 0);
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().bolt_at, idx("B3"));
  // Staying (and wobbling a little, inside the exit margin) is the same visit.
  track(at_point(bolt_pos(idx("B3")) + Vec3(0.013, 0, 0)));
  track(at(idx("B3")));
  EXPECT_EQ(count(EventKind::Blocked), 0);
  // A bolt not in the sequence at all is blocked too.
  track(at(idx("B5")));
  ASSERT_EQ(count(EventKind::Blocked), 1);
  EXPECT_EQ(find(EventKind::Blocked)->bolt_at, idx("B5"));
  // Back at B3 after B5: a new visit. B5 again at once is the same visit (the tip has not
  // been away from it for departure_ms); after a real leaving it is a new one.
  track(away());
  track(at(idx("B3")));
  EXPECT_EQ(count(EventKind::Blocked), 1);
  track(at(idx("B5")));
  EXPECT_EQ(count(EventKind::Blocked), 1);
  track(away());
  track(at(idx("B5")));
  EXPECT_EQ(count(EventKind::Blocked), 0);
  leave();
  track(at(idx("B5")));
  EXPECT_EQ(count(EventKind::Blocked), 1);
  EXPECT_FALSE(il.command().enable);
}

TEST_F(InterlockTest, DoneBoltIsBlockedWhenVisitedAgain) {
  arm();
  rundown(true);
  track(at(idx("B1"))); // still there after the OK: same visit, no Blocked
  EXPECT_EQ(count(EventKind::Blocked), 0);
  leave(); // gone for longer than InterlockParams::departure_ms
  track(at(idx("B1")));
  ASSERT_EQ(count(EventKind::Blocked), 1);
  EXPECT_EQ(find(EventKind::Blocked)->bolt_at, idx("B1"));
  EXPECT_EQ(find(EventKind::Blocked)->bolt_due, idx("B2"));
  EXPECT_FALSE(il.command().enable);
}

TEST_F(InterlockTest, RundownIsNotCutWhenTheTipLeaves) {
  arm();
  tool_running = true;
  status();
  EXPECT_NE(find(EventKind::RundownStarted), nullptr);
  EXPECT_TRUE(il.status().rundown);
  track(away()); // the reaction torque swings the tool: the estimate leaves the shape
  EXPECT_TRUE(il.command().enable);
  TrackState s = at(idx("B1"));
  s.tool_axis = tilted(30.0);
  s.hypotheses = {{idx("B1"), 0.5, {}}, {idx("B2"), 0.5, {}}};
  track(s);
  EXPECT_TRUE(il.command().enable);
  tool_running = false;
  status();
  EXPECT_TRUE(il.command().enable); // RUNNING off: waiting for the result
  result(true);
  EXPECT_FALSE(il.command().enable);
  EXPECT_FALSE(il.status().rundown);
}

TEST_F(InterlockTest, SensorFaultDuringARundownDoesNotCutIt) {
  arm();
  tool_running = true;
  status();
  imu_fresh = false;
  for (int i = 0; i < 8; ++i) {
    track(at(idx("B1")));
  }
  EXPECT_TRUE(has_fault(FaultKind::ImuStale));
  EXPECT_TRUE(il.command().enable);
  TrackState s = at(idx("B1"));
  s.valid = false;
  track(s);
  EXPECT_TRUE(has_fault(FaultKind::TrackerInvalid));
  EXPECT_TRUE(il.command().enable);
  tool_running = false;
  status();
  result(true);
  // The result counts, then the fault keeps the tool off.
  ASSERT_NE(find(EventKind::FasteningResult), nullptr);
  EXPECT_TRUE(find(EventKind::FasteningResult)->result.ok);
  EXPECT_EQ(il.status().sequence_index, 1);
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::Fault);
}

TEST_F(InterlockTest, ToolLinkErrorDuringARundownEndsIt) {
  arm();
  tool_running = true;
  status();
  now += kStep;
  keep(il.update_tool_error(now, 110));
  EXPECT_FALSE(il.command().enable);
  EXPECT_FALSE(il.status().rundown);
  ASSERT_NE(find(EventKind::Fault), nullptr);
  EXPECT_EQ(find(EventKind::Fault)->fault, FaultKind::ToolLinkError);
}

TEST_F(InterlockTest, OkAdvancesTheSequenceAndRequestsTheNextPset) {
  arm();
  rundown(true);
  const Event* r = find(EventKind::FasteningResult);
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->result.ok);
  EXPECT_TRUE(r->result.attributed);
  EXPECT_EQ(r->bolt_at, idx("B1"));
  EXPECT_EQ(r->sequence_index, 0);
  EXPECT_EQ(r->result.attempt, 1);
  EXPECT_EQ(r->result.requested_pset, 10);
  EXPECT_EQ(r->result.torque_target_cnm, 2026);
  EXPECT_EQ(r->result.final_angle_ddeg, 1234);
  EXPECT_NE(find(EventKind::PsetRequested), nullptr);
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.command().bolt, idx("B2"));
  EXPECT_EQ(il.command().sequence_index, 1);
  EXPECT_EQ(il.command().pset, 11);
  EXPECT_EQ(il.command().torque_cnm, 2126);
  EXPECT_EQ(il.done()[0], 1);
  // B2 is enabled only after its own readback.
  track(at(idx("B2")));
  EXPECT_EQ(il.status().reason, DisableReason::PsetPending);
  readback();
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, DuplicateResultIsCountedOnce) {
  arm();
  rundown(true);
  now += kStep;
  ToolResult again;
  again.t = now;
  again.result_seq = result_seq; // same RESULT_SEQ
  again.ok = true;
  again.pset = 11;
  keep(il.update_tool_result(again));
  EXPECT_EQ(count(EventKind::FasteningResult), 0);
  EXPECT_EQ(il.status().sequence_index, 1);
  EXPECT_EQ(il.status().alarm, AlarmKind::None);
}

TEST_F(InterlockTest, ResultWithoutSeenRunningCountsForTheEnabledBolt) {
  arm(); // a short rundown can finish between two status polls
  result(true);
  ASSERT_NE(find(EventKind::FasteningResult), nullptr);
  EXPECT_TRUE(find(EventKind::FasteningResult)->result.attributed);
  EXPECT_EQ(il.status().sequence_index, 1);
}

TEST_F(InterlockTest, NokRetriesNeedTheTipToLeaveThenTheAlarmNeedsASupervisor) {
  arm();
  for (int attempt = 1; attempt <= 3; ++attempt) {
    SCOPED_TRACE(attempt);
    rundown(false);
    const Event* r = find(EventKind::FasteningResult);
    ASSERT_NE(r, nullptr);
    EXPECT_FALSE(r->result.ok);
    EXPECT_EQ(r->result.attempt, attempt);
    EXPECT_FALSE(il.command().enable);
    EXPECT_EQ(il.status().sequence_index, 0); // same bolt again
    EXPECT_EQ(il.status().reason, attempt < 3 ? DisableReason::ResultHold : DisableReason::Alarm);
    track(at(idx("B1"))); // still on the bolt: no retry yet, and no Blocked either
    EXPECT_FALSE(il.command().enable);
    EXPECT_EQ(count(EventKind::Blocked), 0);
    if (attempt < 3) {
      EXPECT_EQ(il.status().reason, DisableReason::LeaveAfterNok);
      leave();
      track(at(idx("B1"))); // back: the retry
      EXPECT_TRUE(il.command().enable);
      EXPECT_EQ(il.status().retries_left, 2 - attempt);
    }
  }
  EXPECT_EQ(il.status().alarm, AlarmKind::NokLimit);
  EXPECT_FALSE(il.command().enable);
  command(OperatorCommand::AlarmAcknowledge); // the operator cannot clear a NOK limit
  EXPECT_EQ(find(EventKind::AlarmAcknowledged), nullptr);
  EXPECT_EQ(il.status().alarm, AlarmKind::NokLimit);
  command(OperatorCommand::SupervisorAcknowledge);
  ASSERT_NE(find(EventKind::AlarmAcknowledged), nullptr);
  EXPECT_EQ(find(EventKind::AlarmAcknowledged)->alarm, AlarmKind::NokLimit);
  EXPECT_EQ(il.status().alarm, AlarmKind::None);
  leave();
  track(at(idx("B1")));
  EXPECT_TRUE(il.command().enable);
  EXPECT_EQ(il.status().retries_left, 2);
  rundown(true);
  EXPECT_EQ(il.status().sequence_index, 1);
}

TEST_F(InterlockTest, EnableDropsAfterEveryResultUntilTheMotionEnds) {
  arm();
  TrackState s = at(idx("B1"));
  s.fastening = true;
  track(s); // the IMU sees the rundown
  rundown(false);
  track(s); // still fastening motion: held
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::ResultHold);
  EXPECT_EQ(il.status().alarm, AlarmKind::None);
  track(at(idx("B1")));
  EXPECT_EQ(il.status().reason, DisableReason::LeaveAfterNok);
  leave();
  track(at(idx("B1")));
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, CompletesWhenEveryBoltIsOk) {
  arm();
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    if (i > 0) {
      readback();
      track(at(il.status().due_bolt));
      ASSERT_TRUE(il.command().enable);
    }
    rundown(true);
  }
  const Event* c = find(EventKind::CycleCompleted);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->source, CycleSource::Sequence);
  EXPECT_FALSE(il.status().cycle_active);
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.command().bolt, kNoBolt);
  EXPECT_EQ(il.status().bolts_done, 3);
}

TEST_F(InterlockTest, HolderStartsAndEndsTheCycle) {
  TrackState s = away();
  s.in_holder = true;
  track(s);
  track(s);
  EXPECT_FALSE(il.status().cycle_active);
  track(away()); // taken from the holder
  ASSERT_NE(find(EventKind::CycleStarted), nullptr);
  EXPECT_EQ(find(EventKind::CycleStarted)->source, CycleSource::Holder);
  EXPECT_TRUE(il.status().cycle_active);
  readback();
  track(at(idx("B1")));
  EXPECT_TRUE(il.command().enable);
  rundown(true);
  track(s); // back in the holder with B2, B3 missing
  const Event* a = find(EventKind::CycleAborted);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->source, CycleSource::Holder);
  EXPECT_FALSE(il.status().cycle_active);
  track(away()); // next workpiece: a fresh cycle from B1
  EXPECT_NE(find(EventKind::CycleStarted), nullptr);
  EXPECT_EQ(il.status().sequence_index, 0);
  EXPECT_EQ(il.status().bolts_done, 0);
}

TEST_F(InterlockTest, CommandStartsAndStopsTheCycle) {
  track(away());
  command(OperatorCommand::CycleStart);
  ASSERT_NE(find(EventKind::CycleStarted), nullptr);
  EXPECT_EQ(find(EventKind::CycleStarted)->source, CycleSource::Command);
  command(OperatorCommand::CycleStart); // already active: nothing
  EXPECT_EQ(count(EventKind::CycleStarted), 0);
  readback();
  track(at(idx("B1")));
  EXPECT_TRUE(il.command().enable);
  command(OperatorCommand::CycleStop);
  ASSERT_NE(find(EventKind::CycleAborted), nullptr);
  EXPECT_EQ(find(EventKind::CycleAborted)->source, CycleSource::Command);
  ASSERT_NE(find(EventKind::Disabled), nullptr);
  EXPECT_EQ(find(EventKind::Disabled)->reason, DisableReason::NoCycle);
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.command().pset, 0);
}

// Issue 12: with a rework (loosen) Pset configured, a NOK is loosened at the same bolt
// before the retry: the tool stays disabled until that Pset is read back, is enabled there
// without the tip leaving, the loosen run is a Reworked event (not an attempt; tried again
// while NOK), and the bolt's own Pset comes back for the retry, which counts.
TEST_F(InterlockTest, WithAReworkPsetANokIsLoosenedAtTheBoltBeforeTheRetry) {
  station.interlock.rework_pset = 90;
  il = Interlock(station);
  arm();
  rundown(false); // NOK at B1
  ASSERT_EQ(count(EventKind::FasteningResult), 1);
  EXPECT_EQ(find(EventKind::FasteningResult)->result.attempt, 1);
  EXPECT_EQ(il.command().pset, 90);
  EXPECT_EQ(count(EventKind::PsetRequested), 1);
  track(at(idx("B1")));
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::PsetPending);
  readback();
  track(at(idx("B1"))); // still on the bolt: no leaving needed
  ASSERT_TRUE(il.command().enable) << to_string(il.status().reason);
  EXPECT_EQ(il.command().bolt, idx("B1"));

  rundown(false); // the loosening failed: loosen again, still with the rework Pset
  ASSERT_EQ(count(EventKind::Reworked), 1);
  EXPECT_EQ(count(EventKind::FasteningResult), 0);
  EXPECT_FALSE(find(EventKind::Reworked)->result.ok);
  EXPECT_EQ(il.command().pset, 90);
  track(at(idx("B1")));
  ASSERT_TRUE(il.command().enable);
  rundown(true); // loosened
  ASSERT_EQ(count(EventKind::Reworked), 1);
  const Event& w = *find(EventKind::Reworked);
  EXPECT_TRUE(w.result.ok);
  EXPECT_EQ(w.result.requested_pset, 90);
  EXPECT_EQ(w.result.attempt, 1) << "the NOK it loosened";
  EXPECT_EQ(w.bolt_at, idx("B1"));
  EXPECT_EQ(il.command().pset, 10) << "B1's own Pset for the retry";
  EXPECT_EQ(il.status().nok_count, 1);
  track(at(idx("B1")));
  EXPECT_FALSE(il.command().enable);
  readback();
  track(at(idx("B1")));
  ASSERT_TRUE(il.command().enable);
  rundown(true); // the retry
  ASSERT_EQ(count(EventKind::FasteningResult), 1);
  EXPECT_TRUE(find(EventKind::FasteningResult)->result.ok);
  EXPECT_EQ(find(EventKind::FasteningResult)->result.attempt, 2);
  EXPECT_EQ(il.status().due_bolt, idx("B2"));
  EXPECT_EQ(il.command().pset, 11);
}

// A rework run that reports another Pset than the rework one: the controller is not doing
// what was selected, a latched mismatch.
TEST_F(InterlockTest, AReworkRunWithTheWrongPsetIsAMismatch) {
  station.interlock.rework_pset = 90;
  il = Interlock(station);
  arm();
  rundown(false);
  readback();
  track(at(idx("B1")));
  ASSERT_TRUE(il.command().enable);
  tool_running = true;
  status();
  tool_running = false;
  status();
  result(true, -80); // pset 10, B1's own
  EXPECT_EQ(count(EventKind::Reworked), 1);
  EXPECT_TRUE(has_fault(FaultKind::ConfigMismatch));
  EXPECT_FALSE(il.command().enable);
}

TEST_F(InterlockTest, ResumesAtTheFirstBoltNotOk) {
  track(away());
  const int ok[] = {0, 1};
  now += kStep;
  keep(il.resume_cycle(now, ok));
  const Event* c = find(EventKind::CycleStarted);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->source, CycleSource::Resume);
  EXPECT_EQ(c->sequence_index, 2);
  EXPECT_EQ(c->bolt_due, idx("B3"));
  EXPECT_EQ(il.command().bolt, idx("B3"));
  EXPECT_EQ(il.command().pset, 12);
  EXPECT_EQ(il.status().bolts_done, 2);
  ASSERT_NE(find(EventKind::AnchorNeeded), nullptr);
  EXPECT_EQ(find(EventKind::AnchorNeeded)->bolt_at, idx("B2")); // the last bolt done
  track(at(idx("B1")));                                         // done before the restart: blocked
  EXPECT_EQ(count(EventKind::Blocked), 1);
  readback();
  track(at(idx("B3"))); // the restarted tracker's word is not enough yet
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::AnchorPending);
  now += kStep;
  keep(il.anchor_at_bolt(now, kNoBolt)); // nothing identified
  EXPECT_EQ(find(EventKind::Anchored), nullptr);
  now += kStep;
  keep(il.anchor_at_bolt(now, idx("B2"))); // identified at the last bolt done
  ASSERT_NE(find(EventKind::Anchored), nullptr);
  track(at(idx("B2")));
  EXPECT_EQ(count(EventKind::Blocked), 0) << "the anchoring touch is not a Blocked try";
  track(at(idx("B3")));
  EXPECT_TRUE(il.command().enable);
  rundown(true);
  EXPECT_NE(find(EventKind::CycleCompleted), nullptr);
}

// The journal's NOKs at the due bolt survive a restart: with nok_retries 2 and two NOKs
// recorded, one retry is left; three recorded raise the NOK limit again at once.
TEST_F(InterlockTest, ResumeKeepsTheNokCountOfTheDueBolt) {
  track(away());
  const int ok[] = {0, 1};
  now += kStep;
  keep(il.resume_cycle(now, ok, {}, 2));
  EXPECT_EQ(il.status().nok_count, 2);
  EXPECT_EQ(il.status().retries_left, 0);
  EXPECT_EQ(find(EventKind::Alarm), nullptr);
  now += kStep;
  keep(il.anchor_at_bolt(now, idx("B2")));
  readback();
  track(at(idx("B3")));
  ASSERT_TRUE(il.command().enable) << to_string(il.status().reason);
  rundown(false); // the third NOK: over the limit
  ASSERT_NE(find(EventKind::Alarm), nullptr);
  EXPECT_EQ(il.status().alarm, AlarmKind::NokLimit);

  now += kStep;
  keep(il.resume_cycle(now, ok, {}, 3));
  ASSERT_NE(find(EventKind::Alarm), nullptr);
  EXPECT_EQ(find(EventKind::Alarm)->alarm, AlarmKind::NokLimit);
  EXPECT_EQ(il.status().nok_count, 3);
}

TEST_F(InterlockTest, ResumedCycleReanchorsInTheHolderWithoutEndingIt) {
  track(away());
  const int ok[] = {0};
  now += kStep;
  keep(il.resume_cycle(now, ok));
  readback();
  TrackState seated = away();
  seated.in_holder = true;
  track(seated); // the operator re-seats the tool, as asked
  ASSERT_NE(find(EventKind::Anchored), nullptr);
  EXPECT_EQ(find(EventKind::Anchored)->source, CycleSource::Holder);
  EXPECT_EQ(find(EventKind::CycleAborted), nullptr);
  EXPECT_TRUE(il.status().cycle_active);
  track(away()); // lifted again
  EXPECT_EQ(find(EventKind::CycleStarted), nullptr) << "the resumed cycle goes on";
  track(at(idx("B2")));
  EXPECT_TRUE(il.command().enable);
  rundown(true);
  leave();
  track(seated); // now a seat ends the cycle (B3 missing)
  EXPECT_NE(find(EventKind::CycleAborted), nullptr);
}

TEST_F(InterlockTest, CommandCycleWithTheToolSeatedIsNotEndedWhenTheSeatIsRecognised) {
  track(away()); // start-up: the tracker does not yet call the tool seated
  command(OperatorCommand::CycleStart);
  TrackState seated = away();
  seated.in_holder = true;
  track(seated); // 0.3 s later it does: no empty aborted cycle
  EXPECT_EQ(find(EventKind::CycleAborted), nullptr);
  EXPECT_TRUE(il.status().cycle_active);
  track(away()); // lifted: the same cycle
  EXPECT_EQ(find(EventKind::CycleStarted), nullptr);
  track(seated); // put back after a lift: ends it
  EXPECT_NE(find(EventKind::CycleAborted), nullptr);
}

TEST_F(InterlockTest, ResumeWithAGapResumesAtTheGap) {
  track(away());
  const int ok[] = {1, 7, -1}; // 7 and -1 are outside the sequence: ignored
  now += kStep;
  keep(il.resume_cycle(now, ok));
  EXPECT_EQ(il.status().sequence_index, 0);
  readback();
  now += kStep;
  keep(il.anchor_at_bolt(now, idx("B2")));
  track(at(idx("B1")));
  rundown(true);
  EXPECT_EQ(il.status().sequence_index, 2); // B2 was already OK
}

TEST_F(InterlockTest, ResumeWithEverythingOkCompletes) {
  const int ok[] = {0, 1, 2};
  now += kStep;
  keep(il.resume_cycle(now, ok));
  EXPECT_NE(find(EventKind::CycleCompleted), nullptr);
  EXPECT_FALSE(il.status().cycle_active);
}

} // namespace
} // namespace fastrack::interlock::testing

namespace fastrack::interlock::testing {
namespace {

TEST_F(InterlockTest, SkipLeavesTheDueBoltAndAdvancesButNotDuringARundown) {
  arm(); // B1 due and enabled
  tool_running = true;
  status(); // a rundown runs: a skip now would leave a half-tightened joint unrecorded
  command(OperatorCommand::SkipBolt);
  EXPECT_EQ(count(EventKind::BoltSkipped), 0);
  EXPECT_EQ(il.status().due_bolt, idx("B1"));
  tool_running = false;
  status();
  result(false); // NOK: B1 stays due
  leave();
  command(OperatorCommand::SkipBolt);
  ASSERT_EQ(count(EventKind::BoltSkipped), 1);
  const Event* skipped = find(EventKind::BoltSkipped);
  EXPECT_EQ(skipped->bolt_due, idx("B1"));
  EXPECT_EQ(skipped->sequence_index, 0);
  EXPECT_EQ(il.status().sequence_index, 1);
  EXPECT_EQ(il.done()[0], Interlock::kSkipped);
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(count(EventKind::PsetRequested), 1); // the next bolt's Pset before any enable
  // Without a cycle there is nothing to skip.
  command(OperatorCommand::CycleStop);
  command(OperatorCommand::SkipBolt);
  EXPECT_EQ(count(EventKind::BoltSkipped), 0);
}

} // namespace
} // namespace fastrack::interlock::testing
