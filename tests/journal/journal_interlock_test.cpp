// The interlock's decisions as journal rows, and recovery: the open cycle in
// the journal puts a fresh interlock back at the first bolt neither OK nor skipped.
#include "journal_fixture.hpp"

#include <fastrack/interlock/interlock.hpp>
#include <fastrack/journal/interlock_records.hpp>

namespace fastrack::journal::testing {
namespace {

config::Station station_abc() {
  config::Station s;
  s.name = "journal-interlock";
  for (int i = 0; i < 3; ++i) {
    config::Bolt b;
    b.id = std::string(1, static_cast<char>('A' + i));
    b.position = {0.1 * i, 0.0, 0.0};
    b.torque_nm = 30.5;
    b.pset = 7 + i;
    s.bolts.push_back(b);
  }
  s.sequence = {"A", "B", "C"};
  return s;
}

/// Drives an interlock through fastenings at the due bolt, journaling every event.
struct Station {
  config::Station config = station_abc();
  interlock::Interlock il{config};
  Journal& journal;
  std::optional<std::int64_t> cycle;
  TimeNs t = 1'000'000'000;
  std::uint32_t seq = 0;

  explicit Station(Journal& j)
      : journal(j) {}

  void record(std::span<const interlock::Event> events) {
    for (const auto& e : events) {
      // A resumed cycle continues the journal's open one.
      if (e.kind == interlock::EventKind::CycleStarted &&
          e.source != interlock::CycleSource::Resume) {
        cycle = journal.start_cycle(config.name, config.sequence, e.t);
      }
      journal.record_event(event_record(e, config, cycle));
      if (e.kind == interlock::EventKind::FasteningResult && e.result.attributed) {
        journal.record_fastening(fastening_record(e, config, *cycle, "test-tracker"));
      }
      if (e.kind == interlock::EventKind::CycleCompleted) {
        journal.end_cycle(*cycle, e.t, CycleState::Complete);
      }
    }
  }
  TrackState at_due() const {
    TrackState s;
    s.tip = Vec3(0.5, 0.5, 0.5); // no bolt due (cycle over): somewhere else
    if (il.status().due_bolt != kNoBolt) {
      const auto& p = config.bolts[static_cast<std::size_t>(il.status().due_bolt)].position;
      s.tip = Vec3(p[0], p[1], p[2]);
    }
    s.tip_sigma = 0.002;
    s.valid = true;
    return s;
  }
  void fasten(bool ok) {
    t += 10'000'000;
    record(il.update_tool_status({t, true, false, false, 0, -1}));
    const ToolCommand c = il.command();
    record(
        il.update_pset_readback({t, c.sequence_index, c.pset, c.torque_cnm, c.pset, c.torque_cnm}));
    t += 10'000'000;
    record(il.update_track(at_due(), t, {t, t, t}));
    ASSERT_TRUE(il.command().enable);
    t += 10'000'000;
    record(il.update_tool_result({t, ++seq, ok, 1, 1, ok ? c.torque_cnm : 100, 455, c.pset}));
    t += 10'000'000;
    record(il.update_track(TrackState{at_due()}, t, {t, t, t})); // calm sample
  }
  /// The operator takes the tool off the bolt (after a NOK, before the retry).
  void leave() {
    TrackState away = at_due();
    away.tip += Vec3(0.0, 0.0, 0.1);
    for (int i = 0; i < 30; ++i) {
      t += 10'000'000;
      record(il.update_track(away, t, {t, t, t}));
    }
  }
};

TEST_F(JournalTest, InterlockResultsAndEventsBecomeRows) {
  Journal j(dir / "journal.db");
  Station st(j);
  st.t += 10'000'000;
  st.record(st.il.update_command(interlock::OperatorCommand::CycleStart, st.t));
  st.fasten(true);
  st.fasten(false);
  ASSERT_TRUE(st.cycle.has_value());
  const auto rows = j.fastenings(*st.cycle);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].bolt, "A");
  EXPECT_EQ(rows[0].sequence_index, 0);
  EXPECT_TRUE(rows[0].ok);
  EXPECT_EQ(rows[0].pset, 7);
  EXPECT_EQ(rows[0].torque_target_cnm, 3050);
  EXPECT_EQ(rows[0].final_torque_cnm, 3050);
  EXPECT_EQ(rows[0].final_angle_ddeg, 455);
  EXPECT_EQ(rows[0].identified_by, "test-tracker");
  EXPECT_DOUBLE_EQ(rows[0].confidence, 1.0);
  EXPECT_EQ(rows[1].bolt, "B");
  EXPECT_FALSE(rows[1].ok);
  EXPECT_EQ(rows[1].attempt, 1);
  const auto events = j.events(st.cycle);
  const auto has = [&](const std::string& kind, const std::string& message) {
    return std::any_of(events.begin(), events.end(), [&](const EventRecord& e) {
      return e.kind == kind && e.message == message;
    });
  };
  EXPECT_TRUE(has("FasteningResult", "FasteningResult: A OK, 30.50 N·m, 45.5°, pset 7, attempt 1"));
  EXPECT_TRUE(has("Enabled", "Enabled: B (position 2 of 3)"));
  EXPECT_THROW(fastening_record(interlock::Event{}, st.config, 1, "x"), std::invalid_argument);
}

TEST_F(JournalTest, RestartResumesTheInterlockAtTheFirstBoltNotOk) {
  const auto path = dir / "journal.db";
  std::int64_t cycle = 0;
  {
    Journal j(path);
    Station st(j);
    st.t += 10'000'000;
    st.record(st.il.update_command(interlock::OperatorCommand::CycleStart, st.t));
    st.fasten(true);
    st.fasten(false);
    st.leave();
    st.fasten(true); // B OK on its second attempt
    cycle = *st.cycle;
  } // stationd stops here, mid-cycle

  Journal j(path);
  const auto open = j.open_cycle();
  ASSERT_TRUE(open.has_value());
  EXPECT_EQ(open->cycle.id, cycle);
  EXPECT_EQ(open->resume_position(), 2);
  Station st(j);
  st.cycle = open->cycle.id;
  const auto ok = open->ok_positions();
  st.record(st.il.resume_cycle(st.t, ok));
  st.record(st.il.anchor_at_bolt(st.t, 1)); // the restarted tracker identifies B, done
  EXPECT_EQ(st.il.status().sequence_index, 2);
  EXPECT_EQ(st.il.command().pset, 9); // C's
  st.fasten(true);
  const auto c = j.cycle(cycle);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->state, CycleState::Complete);
  EXPECT_FALSE(j.open_cycle().has_value());
}

TEST_F(JournalTest, RestartKeepsASkippedBoltSkipped) {
  const auto path = dir / "journal.db";
  std::int64_t cycle = 0;
  {
    Journal j(path);
    Station st(j);
    st.t += 10'000'000;
    st.record(st.il.update_command(interlock::OperatorCommand::CycleStart, st.t));
    st.fasten(true);
    st.t += 10'000'000;
    st.record(st.il.update_command(interlock::OperatorCommand::SkipBolt, st.t)); // B
    ASSERT_EQ(st.il.status().sequence_index, 2);
    cycle = *st.cycle;
  } // stationd stops here, mid-cycle, with C due

  Journal j(path);
  const auto open = j.open_cycle();
  ASSERT_TRUE(open.has_value());
  EXPECT_EQ(open->resume_position(), 2);
  Station st(j);
  st.cycle = open->cycle.id;
  const auto ok = open->ok_positions();
  const auto skipped = open->skipped_positions();
  st.record(st.il.resume_cycle(st.t, ok, skipped));
  EXPECT_EQ(st.il.status().sequence_index, 2); // C due, not B again
  EXPECT_EQ(st.il.done()[1], interlock::Interlock::kSkipped);
  EXPECT_EQ(st.il.done()[0], interlock::Interlock::kOk);
  st.record(st.il.anchor_at_bolt(st.t, 0)); // re-anchored at A, the last bolt done OK
  EXPECT_EQ(st.il.command().pset, 9);       // C's
  st.fasten(true);
  const auto c = j.cycle(cycle);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->state, CycleState::Complete);
}

} // namespace
} // namespace fastrack::journal::testing
