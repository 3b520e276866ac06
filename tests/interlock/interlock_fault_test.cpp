// Alarms and faults: what raises them, that they disable the tool, and what
// it takes to recover.
#include "interlock_fixture.hpp"

namespace fastrack::interlock::testing {
namespace {

TEST_F(InterlockTest, FasteningWhileDisabledIsABypassAlarm) {
  track(away());
  command(OperatorCommand::CycleStart);
  readback();
  track(away());
  now += 1'000'000'000; // well past any disable grace
  TrackState s = at(idx("B3"));
  s.fastening = true;
  track(s);
  ASSERT_EQ(count(EventKind::Alarm), 1);
  EXPECT_EQ(find(EventKind::Alarm)->alarm, AlarmKind::Bypass);
  EXPECT_EQ(find(EventKind::Alarm)->bolt_at, idx("B3"));
  track(s); // the same fastening: no second alarm
  EXPECT_EQ(count(EventKind::Alarm), 0);
  // Disabled at the due bolt until acknowledged.
  track(at(idx("B1")));
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::Alarm);
  command(OperatorCommand::AlarmAcknowledge);
  track(at(idx("B1")));
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, ImuRundownWhileTheControllerReportsItDisabledIsNoAlarm) {
  // The controller's own word (ENABLED_ECHO off, RUNNING off, fresh) says the tool did
  // not run: an IMU rundown signature then is not a fastening while disabled.
  echo_known = true;
  track(away());
  command(OperatorCommand::CycleStart);
  readback();
  track(away());
  now += 1'000'000'000;
  status(); // the controller is polled: its report is fresh when the IMU sees the rundown
  TrackState s = at(idx("B3"));
  s.fastening = true;
  track(s);
  track(s);
  EXPECT_EQ(il.status().alarm, AlarmKind::None);
  EXPECT_EQ(count(EventKind::Alarm), 0);
  // The controller reporting RUNNING while disabled is the alarm.
  tool_running = true;
  status();
  ASSERT_NE(find(EventKind::Alarm), nullptr);
  EXPECT_EQ(find(EventKind::Alarm)->alarm, AlarmKind::RunningDisabled);
}

// The IMU's late echo of an enabled rundown, read only 1.2 s after its result (the samples
// waited in the serial line's buffer): its own time says 0.3 s, so it is that rundown's echo.
// The same vibration sampled 1.5 s after the result is a bypass.
TEST_F(InterlockTest, AnEchoReadLateIsTimedByItsSampleNotByItsReading) {
  arm();
  rundown(true);
  const TimeNs result_at = now;
  TrackState echo = away();
  echo.fastening = true;
  now = result_at + 1'200'000'000;
  echo.t = result_at + 300'000'000;
  keep(il.update_track(echo, now, links()));
  EXPECT_EQ(find(EventKind::Alarm), nullptr) << "an echo 0.3 s after the result is no bypass";
  echo.fastening = false;
  keep(il.update_track(echo, now, links()));
  now += 300'000'000;
  echo.fastening = true;
  echo.t = result_at + 1'500'000'000;
  keep(il.update_track(echo, now, links()));
  ASSERT_NE(find(EventKind::Alarm), nullptr);
  EXPECT_EQ(find(EventKind::Alarm)->alarm, AlarmKind::Bypass);
}

TEST_F(InterlockTest, ImuRundownWithTheControllersReportStaleIsABypass) {
  // Its report is older than the tool staleness limit: it cannot vouch.
  echo_known = true;
  track(away());
  command(OperatorCommand::CycleStart);
  readback();
  status();
  now += 1'000'000'000;
  TrackState s = at(idx("B3"));
  s.fastening = true;
  now += kStep;
  keep(il.update_track(s, now, links()));
  ASSERT_NE(find(EventKind::Alarm), nullptr);
  EXPECT_EQ(find(EventKind::Alarm)->alarm, AlarmKind::Bypass);
}

TEST_F(InterlockTest, FasteningWithoutACycleIsABypassAlarm) {
  track(away());
  now += 1'000'000'000;
  TrackState s = away();
  s.fastening = true;
  track(s);
  ASSERT_NE(find(EventKind::Alarm), nullptr);
  EXPECT_EQ(find(EventKind::Alarm)->alarm, AlarmKind::Bypass);
}

TEST_F(InterlockTest, FasteningJustAfterAResultIsNotABypass) {
  arm();
  rundown(true); // enable off with the result
  TrackState s = at(idx("B1"));
  s.fastening = true; // the detector lags the end of the rundown
  track(s);
  EXPECT_EQ(il.status().alarm, AlarmKind::None);
}

TEST_F(InterlockTest, FasteningDetectedLateAfterAShortRundownIsNotABypass) {
  // A 0.3 s rundown: its result comes before the IMU's detector has seen enough of
  // the vibration, which it reports a few hundred ms later (here 500 ms).
  arm();
  rundown(true);
  for (int i = 0; i < 50; ++i) {
    track(at(idx("B1")));
  }
  TrackState s = at(idx("B1"));
  s.fastening = true;
  track(s);
  EXPECT_EQ(il.status().alarm, AlarmKind::None);
  EXPECT_EQ(count(EventKind::Alarm), 0);
}

TEST_F(InterlockTest, FasteningLongAfterTheLastResultIsABypass) {
  arm();
  rundown(true);
  leave(1100.0); // past InterlockParams::fastening_lag_ms
  TrackState s = at(idx("B3"));
  s.fastening = true;
  track(s);
  ASSERT_EQ(count(EventKind::Alarm), 1);
  EXPECT_EQ(find(EventKind::Alarm)->alarm, AlarmKind::Bypass);
}

TEST_F(InterlockTest, RunningWhileDisabledIsAnAlarm) {
  track(away());
  command(OperatorCommand::CycleStart);
  readback();
  track(away());
  tool_running = true;
  status();
  ASSERT_NE(find(EventKind::Alarm), nullptr);
  EXPECT_EQ(find(EventKind::Alarm)->alarm, AlarmKind::RunningDisabled);
  EXPECT_FALSE(il.command().enable);
}

TEST_F(InterlockTest, ResultNobodyEnabledIsAnUnattributedAlarm) {
  track(away());
  command(OperatorCommand::CycleStart);
  readback();
  result(true);
  const Event* r = find(EventKind::FasteningResult);
  ASSERT_NE(r, nullptr);
  EXPECT_FALSE(r->result.attributed);
  EXPECT_EQ(il.status().sequence_index, 0); // nothing counted
  EXPECT_EQ(il.status().alarm, AlarmKind::RunningDisabled);
}

TEST_F(InterlockTest, StaleLinksFaultAndClearByThemselves) {
  arm();
  imu_fresh = false;
  for (int i = 0; i < 7; ++i) { // late at 60 ms (a warning), still late at 70 ms: the fault
    track(at(idx("B1")));
  }
  EXPECT_TRUE(has_fault(FaultKind::ImuStale));
  EXPECT_FALSE(il.command().enable);
  imu_fresh = true;
  track(at(idx("B1")));
  EXPECT_FALSE(has_fault(FaultKind::ImuStale));
  ASSERT_NE(find(EventKind::FaultCleared), nullptr);
  EXPECT_EQ(find(EventKind::FaultCleared)->fault, FaultKind::ImuStale);
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, LinksGoStaleWithoutAnySampleViaThePeriodicCheck) {
  arm();
  now += 60'000'000; // no IMU sample for 60 ms
  keep(il.update_links(now, {imu_last, now, now}));
  ASSERT_NE(find(EventKind::LateWarning), nullptr); // one late check: a warning
  EXPECT_EQ(find(EventKind::LateWarning)->fault, FaultKind::ImuStale);
  EXPECT_EQ(find(EventKind::Fault), nullptr);
  EXPECT_TRUE(il.command().enable);
  now += kStep; // the next periodic check: still nothing
  keep(il.update_links(now, {imu_last, now, now}));
  ASSERT_NE(find(EventKind::Fault), nullptr);
  EXPECT_EQ(find(EventKind::Fault)->fault, FaultKind::ImuStale);
  EXPECT_FALSE(il.command().enable);
}

TEST_F(InterlockTest, ToolLinkStaleFaults) {
  arm();
  tick(400'000'000);
  EXPECT_FALSE(has_fault(FaultKind::ToolLinkStale));
  tick(110'000'000);
  EXPECT_FALSE(has_fault(FaultKind::ToolLinkStale)); // late once: a warning
  tick(kStep);
  EXPECT_TRUE(has_fault(FaultKind::ToolLinkStale));
  EXPECT_FALSE(il.command().enable);
  track(at(idx("B1"))); // a status poll comes through again
  EXPECT_FALSE(has_fault(FaultKind::ToolLinkStale));
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, ToolLinkErrorNeedsASuccessfulTransactionAndAReset) {
  arm();
  now += kStep;
  keep(il.update_tool_error(now, 110));
  EXPECT_TRUE(has_fault(FaultKind::ToolLinkError));
  EXPECT_FALSE(il.status().pset_confirmed); // the registers must be read back again
  EXPECT_NE(find(EventKind::PsetRequested), nullptr);
  command(OperatorCommand::FaultReset); // no transaction since: stays
  EXPECT_TRUE(has_fault(FaultKind::ToolLinkError));
  track(at(idx("B1"))); // status poll succeeds
  EXPECT_TRUE(has_fault(FaultKind::ToolLinkError));
  EXPECT_FALSE(il.command().enable);
  command(OperatorCommand::FaultReset);
  EXPECT_FALSE(has_fault(FaultKind::ToolLinkError));
  track(at(idx("B1")));
  EXPECT_EQ(il.status().reason, DisableReason::PsetPending);
  readback();
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, ToolFaultBitNeedsToClearAndAReset) {
  arm();
  tool_fault = true;
  status();
  EXPECT_TRUE(has_fault(FaultKind::ToolFault));
  EXPECT_FALSE(il.command().enable);
  command(OperatorCommand::FaultReset); // FAULT bit still on
  EXPECT_TRUE(has_fault(FaultKind::ToolFault));
  tool_fault = false;
  status();
  EXPECT_TRUE(has_fault(FaultKind::ToolFault)); // latched
  command(OperatorCommand::FaultReset);
  EXPECT_FALSE(has_fault(FaultKind::ToolFault));
  track(at(idx("B1")));
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, TrackerInvalidAndDivergedFaultAndClear) {
  arm();
  TrackState s = at(idx("B1"));
  s.valid = false;
  track(s);
  EXPECT_TRUE(has_fault(FaultKind::TrackerInvalid));
  EXPECT_FALSE(il.command().enable);
  s.valid = true;
  s.tip_sigma = 0.021; // above max_tip_sigma_m = 0.02
  track(s);
  EXPECT_FALSE(has_fault(FaultKind::TrackerInvalid));
  EXPECT_TRUE(has_fault(FaultKind::TrackerDiverged));
  EXPECT_FALSE(il.command().enable);
  s.tip_sigma = std::nan("");
  track(s);
  EXPECT_TRUE(has_fault(FaultKind::TrackerDiverged));
  s.tip_sigma = 0.004;
  track(s);
  EXPECT_EQ(il.status().faults, 0u);
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, AnUnobservedHeadingBlocksAndSaysWhy) {
  // The tracker turned about the tracked point with nothing to see its heading by: the tip
  // may be anywhere on a circle, so the tool stays off, and the fault names that reason.
  arm();
  TrackState s = at(idx("B1"));
  s.valid = false;
  s.heading_unobserved = true;
  track(s);
  EXPECT_TRUE(has_fault(FaultKind::HeadingUnobserved));
  EXPECT_FALSE(has_fault(FaultKind::TrackerInvalid));
  EXPECT_FALSE(il.command().enable);
  EXPECT_NE(std::string(to_string(FaultKind::HeadingUnobserved)).find("heading unobserved"),
            std::string::npos);
  s.valid = true; // translation seen again
  s.heading_unobserved = false;
  track(s);
  EXPECT_FALSE(has_fault(FaultKind::HeadingUnobserved));
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, PsetReadbackMismatchIsAConfigFault) {
  track(away());
  command(OperatorCommand::CycleStart);
  readback(+1); // the tool controller selected another Pset
  ASSERT_NE(find(EventKind::Fault), nullptr);
  EXPECT_EQ(find(EventKind::Fault)->fault, FaultKind::ConfigMismatch);
  EXPECT_FALSE(il.status().pset_confirmed);
  track(at(idx("B1")));
  EXPECT_FALSE(il.command().enable);
  readback(); // now right, but the fault is latched
  track(at(idx("B1")));
  EXPECT_FALSE(il.command().enable);
  command(OperatorCommand::FaultReset);
  track(at(idx("B1")));
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, TorqueReadbackMismatchIsAConfigFault) {
  track(away());
  command(OperatorCommand::CycleStart);
  now += kStep;
  PsetReadback r;
  r.t = now;
  r.sequence_index = il.command().sequence_index;
  r.pset = il.command().pset;
  r.torque_cnm = il.command().torque_cnm;
  r.pset_active = r.pset;
  r.torque_readback_cnm = r.torque_cnm - 1;
  keep(il.update_pset_readback(r));
  EXPECT_TRUE(has_fault(FaultKind::ConfigMismatch));
}

TEST_F(InterlockTest, ResultWithAnotherPsetIsNotAcceptedAndFaults) {
  arm();
  tool_running = true;
  status();
  tool_running = false;
  status();
  result(true, +3);
  const Event* r = find(EventKind::FasteningResult);
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->result.tool_ok);
  EXPECT_FALSE(r->result.ok);
  EXPECT_EQ(il.status().sequence_index, 0);
  EXPECT_TRUE(has_fault(FaultKind::ConfigMismatch));
}

TEST_F(InterlockTest, MissingResultAfterRunningFaults) {
  arm();
  tool_running = true;
  status();
  tool_running = false;
  status();
  // Status polls keep coming (RUNNING off), but no result.
  for (int i = 0; i < 19; ++i) {
    now += 90'000'000;
    status();
  }
  EXPECT_TRUE(il.command().enable); // 1.9 s
  EXPECT_FALSE(has_fault(FaultKind::ResultMissing));
  now += 190'000'000;
  status(); // 2.1 s
  EXPECT_TRUE(has_fault(FaultKind::ResultMissing));
  EXPECT_FALSE(il.command().enable);
  track(at(idx("B1")));
  EXPECT_FALSE(il.command().enable);
  command(OperatorCommand::FaultReset);
  track(at(idx("B1")));
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, FaultsAreReportedOnceWhileTheyLast) {
  arm();
  TrackState s = at(idx("B1"));
  s.valid = false;
  track(s);
  EXPECT_EQ(count(EventKind::Fault), 1);
  track(s);
  track(s);
  EXPECT_EQ(count(EventKind::Fault), 0);
  EXPECT_EQ(il.dropped_events(), 0u);
}

} // namespace
} // namespace fastrack::interlock::testing

namespace fastrack::interlock::testing {
namespace {

// Issue 12: the balancer's own word that a node is lost (heartbeat) disables at once, while
// its positions are still fresh: newest-time merging of the link times must not hide it.
TEST_F(InterlockTest, ALostBalancerNodeFaultsAtOnceWhilePositionsAreFresh) {
  arm();
  ASSERT_TRUE(il.command().enable);
  now += kStep;
  LinkTimes l = links();
  l.balancer_lost = true;
  keep(il.update_track(at(idx("B1")), now, l));
  EXPECT_TRUE(has_fault(FaultKind::BalancerStale));
  EXPECT_FALSE(il.command().enable);
  track(at(idx("B1"))); // the node is back (links() says not lost): clears by itself
  EXPECT_FALSE(has_fault(FaultKind::BalancerStale));
}

} // namespace
} // namespace fastrack::interlock::testing
