// "No allocation per update after construction": count every operator new
// while a whole cycle runs through the interlock.
#include "interlock_fixture.hpp"

#include <fastrack/testsupport/allocation_count.hpp>

namespace fastrack::interlock::testing {
namespace {

TEST(InterlockAllocation, AWholeCycleAllocatesNothing) {
  const config::Station station = make_station();
  Interlock il{station};
  // Inputs built up front: only the interlock's own work is counted.
  std::vector<TrackState> at_bolt(3);
  for (int i = 0; i < 3; ++i) {
    const auto& p = station.bolts[static_cast<std::size_t>(i)].position;
    at_bolt[static_cast<std::size_t>(i)].tip = Vec3(p[0], p[1], p[2]);
    at_bolt[static_cast<std::size_t>(i)].valid = true;
    at_bolt[static_cast<std::size_t>(i)].tip_sigma = 0.003;
    at_bolt[static_cast<std::size_t>(i)].hypotheses = {{i, 0.9, {0, 1}}, {i, 0.1, {1, 0}}};
  }
  TrackState elsewhere = at_bolt[0];
  elsewhere.tip = Vec3(0.35, 0.0, 0.0);
  elsewhere.hypotheses = {{kNoBolt, 1.0, {}}};
  std::vector<Event> seen;
  seen.reserve(1000);

  const long before = testsupport::allocations();
  TimeNs t = 1'000'000'000;
  const auto step = [&] { return t += 10'000'000; };
  const auto keep = [&](std::span<const Event> e) {
    for (const Event& ev : e) {
      seen.push_back(ev); // reserved: no allocation
    }
  };
  keep(il.update_command(OperatorCommand::CycleStart, step()));
  std::uint32_t seq = 1;
  for (int i = 0; i < 3; ++i) {
    ToolStatus st{step(), true, false, false, 0, -1};
    keep(il.update_tool_status(st));
    keep(il.update_track(elsewhere, step(), {t, t, t}));
    const ToolCommand c = il.command();
    keep(il.update_pset_readback(
        {step(), c.sequence_index, c.pset, c.torque_cnm, c.pset, c.torque_cnm}));
    keep(il.update_track(at_bolt[static_cast<std::size_t>(i)], step(), {t, t, t}));
    st.t = step();
    st.running = true;
    keep(il.update_tool_status(st));
    keep(il.update_links(step(), {t, t, t}));
    keep(il.update_tool_result({step(), ++seq, true, 1, 1, c.torque_cnm, 300, c.pset}));
    (void)il.status();
  }
  const long during = testsupport::allocations() - before;

  EXPECT_EQ(during, 0);
  EXPECT_FALSE(il.status().cycle_active);
  const auto completed = std::count_if(
      seen.begin(), seen.end(), [](const Event& e) { return e.kind == EventKind::CycleCompleted; });
  EXPECT_EQ(completed, 1);
}

} // namespace
} // namespace fastrack::interlock::testing
