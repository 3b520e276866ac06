// The page's board across a stationd restart: the journal's results of the resumed
// cycle (restore) keep each position's NOK count, attempts and the last result; the
// interlock's CycleStarted of the resume does not clear them, a new cycle does.
#include <fastrack/config/station.hpp>
#include <fastrack/hmi/cycle_board.hpp>

#include <gtest/gtest.h>

namespace fastrack::hmi {
namespace {

config::Station board_station() {
  config::Station st;
  st.name = "board";
  for (const char* id : {"B1", "B2", "B3"}) {
    config::Bolt b;
    b.id = id;
    st.bolts.push_back(b);
    st.sequence.push_back(id);
  }
  return st;
}

ResultView board_result(const std::string& bolt, bool ok, int attempt) {
  ResultView r;
  r.valid = true;
  r.bolt = bolt;
  r.ok = ok;
  r.torque_nm = ok ? 25.0 : 5.0;
  r.target_nm = 25.0;
  r.attempt = attempt;
  return r;
}

TEST(CycleBoard, RestoredResultsKeepTheNokCountsThroughTheResume) {
  const config::Station st = board_station();
  CycleBoard board(st);
  // The journal of the open cycle: B1 OK, B2 NOK twice.
  board.restore(0, 0, board_result("B1", true, 1));
  board.restore(1, 1, board_result("B2", false, 1));
  board.restore(1, 1, board_result("B2", false, 2));
  interlock::Event resumed;
  resumed.kind = interlock::EventKind::CycleStarted;
  resumed.source = interlock::CycleSource::Resume;
  board.observe(resumed);

  const std::uint8_t done[] = {1, 0, 0}; // the interlock's: B1 OK
  Snapshot s;
  board.fill(s, done, 1, 0);
  ASSERT_EQ(s.bolts.size(), 3u);
  EXPECT_EQ(s.bolts[0].state, BoltState::Ok);
  EXPECT_EQ(s.bolts[1].state, BoltState::Nok);
  EXPECT_EQ(s.bolts[1].nok, 2);
  EXPECT_EQ(s.bolts[1].attempts, 2);
  EXPECT_TRUE(s.bolts[1].due);
  EXPECT_EQ(s.bolts[2].state, BoltState::Pending);
  EXPECT_EQ(s.bolts[2].nok, 0);
  EXPECT_TRUE(s.last_result.valid);
  EXPECT_EQ(s.last_result.bolt, "B2");
  EXPECT_FALSE(s.last_result.ok);
  EXPECT_EQ(s.last_result.attempt, 2);

  interlock::Event fresh = resumed;
  fresh.source = interlock::CycleSource::Command;
  board.observe(fresh);
  const std::uint8_t none[] = {0, 0, 0};
  board.fill(s, none, 0, 0);
  EXPECT_EQ(s.bolts[1].state, BoltState::Pending);
  EXPECT_EQ(s.bolts[1].nok, 0);
  EXPECT_FALSE(s.last_result.valid);
}

} // namespace
} // namespace fastrack::hmi
