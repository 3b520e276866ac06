// Issue 12: no enable chatter (hysteresis with a dwell, staleness debounce) and faults
// that clear themselves when they should (a Modbus timeout after a run of good
// exchanges), while a configuration mismatch stays latched.
#include "interlock_fixture.hpp"

namespace fastrack::interlock::testing {
namespace {

int transitions(const std::vector<Event>& events) {
  return static_cast<int>(std::count_if(events.begin(), events.end(), [](const Event& e) {
    return e.kind == EventKind::Enabled || e.kind == EventKind::Disabled;
  }));
}

TEST_F(InterlockTest, TipOnTheToleranceEdgeDoesNotFlipEnable) {
  arm();
  // 12 mm tolerance: the estimate wanders 11..14 mm from B1, sample by sample.
  std::vector<Event> all;
  for (int i = 0; i < 40; ++i) {
    const double r = (i % 2 == 0) ? 0.011 : 0.014;
    track(at_point(bolt_pos(idx("B1")) + Vec3(0.0, r, 0.0)));
    all.insert(all.end(), last.begin(), last.end());
  }
  EXPECT_EQ(transitions(all), 0);
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, OutsideTheToleranceForTheDwellDisables) {
  arm();
  const Vec3 edge = bolt_pos(idx("B1")) + Vec3(0.0, 0.014, 0.0);
  track(at_point(edge)); // outside 12 mm, inside 1.5 × 12 = 18 mm
  for (int i = 0; i < 9; ++i) {
    track(at_point(edge));
    EXPECT_TRUE(il.command().enable) << "held at " << (i + 2) * 10 << " ms";
  }
  track(at_point(edge)); // 100 ms outside
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::NotAtDueBolt);
  // And it comes back only inside the tolerance proper.
  track(at_point(edge));
  EXPECT_FALSE(il.command().enable);
  track(at(idx("B1")));
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, BeyondTheWidenedShapeDisablesAtOnce) {
  arm();
  track(at_point(bolt_pos(idx("B1")) + Vec3(0.0, 0.019, 0.0)));
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::NotAtDueBolt);
}

TEST_F(InterlockTest, ABriefAmbiguityWhileEnabledIsHeldForTheDwell) {
  arm();
  TrackState s = at(idx("B1"));
  s.hypotheses = {{idx("B1"), 0.6, {}}, {idx("B2"), 0.4, {}}};
  track(s);
  EXPECT_TRUE(il.command().enable);
  for (int i = 0; i < 10; ++i) {
    track(s);
  }
  EXPECT_FALSE(il.command().enable);
  EXPECT_EQ(il.status().reason, DisableReason::Ambiguous);
}

TEST_F(InterlockTest, RunningHoldsEnableWhateverTheTipDoes) {
  arm();
  tool_running = true;
  status();
  ASSERT_NE(find(EventKind::RundownStarted), nullptr);
  for (int i = 0; i < 30; ++i) {
    track(away());
  }
  EXPECT_TRUE(il.command().enable);
  tool_running = false;
  status();
  result(true);
  EXPECT_FALSE(il.command().enable);
}

TEST_F(InterlockTest, OneLateCheckIsAWarningAndRecoversWithoutAFault) {
  arm();
  // The loop was held up 80 ms: its first check finds the IMU late, then it reads the
  // samples that were waiting.
  now += 80'000'000;
  keep(il.update_links(now, {imu_last, now, now}));
  ASSERT_NE(find(EventKind::LateWarning), nullptr);
  EXPECT_EQ(find(EventKind::Fault), nullptr);
  track(at(idx("B1")));
  EXPECT_FALSE(has_fault(FaultKind::ImuStale));
  EXPECT_TRUE(il.command().enable);
  EXPECT_EQ(count(EventKind::Disabled), 0);
}

TEST_F(InterlockTest, ASecondCheckTooSoonAfterTheWarningDoesNotFault) {
  arm();
  now += 60'000'000;
  keep(il.update_links(now, {imu_last, now, now}));
  now += 2'000'000; // a second periodic check only 2 ms later
  keep(il.update_links(now, {imu_last, now, now}));
  EXPECT_EQ(find(EventKind::Fault), nullptr);
  now += 8'000'000; // 10 ms after the warning, still nothing
  keep(il.update_links(now, {imu_last, now, now}));
  EXPECT_NE(find(EventKind::Fault), nullptr);
}

// The loop was held up 120 ms. Its watchdog finds the IMU late (a warning); then it reads
// the backlog: a tool status timed now and later, and the IMU samples that waited, each
// with its own old arrival time, which is more than the limit behind the status. None of
// these may confirm the fault: only the next periodic check judges, and by then the
// backlog has been read.
TEST_F(InterlockTest, TheBacklogReadAfterAStallNeverConfirmsAStalenessFault) {
  arm();
  const TimeNs stalled_from = now;
  now += 120'000'000;
  keep(il.update_links(now, {imu_last, now, now}));
  ASSERT_NE(find(EventKind::LateWarning), nullptr);
  std::vector<Event> all;
  for (int i = 1; i <= 12; ++i) {
    now += 1'500'000; // the tool status of the backlog, 1.5 ms apart
    const auto st = il.update_tool_status(status_now());
    all.insert(all.end(), st.begin(), st.end());
    const TimeNs arrival = stalled_from + i * kStep; // the samples that waited
    const auto tr = il.update_track(at(idx("B1")), arrival, {arrival, arrival, now});
    all.insert(all.end(), tr.begin(), tr.end());
  }
  EXPECT_TRUE(std::none_of(all.begin(), all.end(), [](const Event& e) {
    return e.kind == EventKind::Fault;
  })) << "a backlog sample judged against a fresher input's time";
  EXPECT_FALSE(has_fault(FaultKind::ImuStale));
  EXPECT_TRUE(il.command().enable);
  imu_last = now; // the last of the backlog arrived just now
  tick(kStep);
  EXPECT_EQ(find(EventKind::Fault), nullptr);
  EXPECT_EQ(count(EventKind::LateWarning), 0);
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, StoppedStreamFaultsWithinTwoChecksOfTheLimit) {
  arm();
  imu_fresh = false;
  TimeNs faulted_after = 0;
  const TimeNs stopped = now;
  for (int i = 0; i < 20 && faulted_after == 0; ++i) {
    tick(kStep);
    if (has_fault(FaultKind::ImuStale)) {
      faulted_after = now - stopped;
    }
  }
  // 50 ms limit + one check period to the warning + one to the fault.
  EXPECT_GT(faulted_after, 50'000'000);
  EXPECT_LE(faulted_after, 70'000'000);
  EXPECT_FALSE(il.command().enable);
}

LinkTimes with_exchanges(LinkTimes l, std::uint64_t n) {
  l.tool_exchanges = n;
  return l;
}

TEST_F(InterlockTest, ModbusTimeoutClearsItselfAfterARunOfGoodExchanges) {
  arm();
  std::uint64_t exchanges = 500;
  keep(il.update_links(now, with_exchanges(links(), exchanges)));
  now += kStep;
  keep(il.update_tool_error(now, 110, exchanges));
  EXPECT_TRUE(has_fault(FaultKind::ToolLinkError));
  EXPECT_FALSE(il.command().enable);
  for (int i = 0; i < 9; ++i) {
    now += kStep;
    keep(il.update_links(now, with_exchanges(links(), ++exchanges)));
  }
  EXPECT_TRUE(has_fault(FaultKind::ToolLinkError)) << "9 good exchanges are not enough";
  // Another timeout in the run starts the count again.
  now += kStep;
  keep(il.update_tool_error(now, 110, exchanges));
  for (int i = 0; i < 9; ++i) {
    now += kStep;
    keep(il.update_links(now, with_exchanges(links(), ++exchanges)));
  }
  EXPECT_TRUE(has_fault(FaultKind::ToolLinkError));
  now += kStep;
  keep(il.update_links(now, with_exchanges(links(), ++exchanges)));
  ASSERT_NE(find(EventKind::FaultCleared), nullptr);
  EXPECT_EQ(find(EventKind::FaultCleared)->fault, FaultKind::ToolLinkError);
  // The registers are read back again before the tool is enabled.
  track(at(idx("B1")));
  EXPECT_EQ(il.status().reason, DisableReason::PsetPending);
  readback();
  EXPECT_TRUE(il.command().enable);
}

TEST_F(InterlockTest, ConfigMismatchFromTheDriverStaysLatched) {
  arm();
  now += kStep;
  keep(il.update_config_error(now));
  EXPECT_TRUE(has_fault(FaultKind::ConfigMismatch));
  std::uint64_t exchanges = 10;
  for (int i = 0; i < 50; ++i) {
    now += kStep;
    keep(il.update_links(now, with_exchanges(links(), ++exchanges)));
  }
  EXPECT_TRUE(has_fault(FaultKind::ConfigMismatch)) << "good exchanges do not clear a mismatch";
  command(OperatorCommand::FaultReset);
  EXPECT_FALSE(has_fault(FaultKind::ConfigMismatch));
}

TEST_F(InterlockTest, NoBlockedAtTheBoltJustFastenedWhileTheTipIsStillThere) {
  arm();
  rundown(true); // B1 OK, B2 due
  for (int i = 0; i < 30; ++i) {
    TrackState s = at_point(bolt_pos(idx("B1")) + Vec3(0.0, (i % 3) * 0.006, 0.0));
    track(s); // the estimate swings out and back as the rundown's vibration ends
    EXPECT_EQ(count(EventKind::Blocked), 0) << i;
  }
  leave();
  track(at(idx("B1"))); // a real return later is a Blocked try
  EXPECT_EQ(count(EventKind::Blocked), 1);
}

} // namespace
} // namespace fastrack::interlock::testing
