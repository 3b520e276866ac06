// The text the journal and the status page show for an event.
#include "interlock_fixture.hpp"

#include <fastrack/interlock/describe.hpp>

namespace fastrack::interlock::testing {
namespace {

TEST_F(InterlockTest, DescribesBlockedWithBothBolts) {
  track(away());
  command(OperatorCommand::CycleStart);
  track(at(idx("B3")));
  const Event* b = find(EventKind::Blocked);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(describe(*b, station), "Blocked: tip at B3, due B1 (position 1 of 3)");
}

TEST_F(InterlockTest, DescribesAResult) {
  arm();
  rundown(false);
  const Event* r = find(EventKind::FasteningResult);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(describe(*r, station), "FasteningResult: B1 NOK, 5.00 N·m, 123.4°, pset 10, attempt 1");
}

TEST(Describe, NamesFaultsAndUnknownBolts) {
  const config::Station s = make_station();
  Event e;
  e.kind = EventKind::Fault;
  e.fault = FaultKind::ToolLinkError;
  EXPECT_EQ(describe(e, s), "Fault: tool link error");
  EXPECT_EQ(bolt_id(s, 4), "B5");
  EXPECT_EQ(bolt_id(s, 5), "");
  EXPECT_EQ(bolt_id(s, kNoBolt), "");
}

} // namespace
} // namespace fastrack::interlock::testing
