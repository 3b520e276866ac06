// BalancerAssembler: boot-up, NMT state, SYNC/TPDO2 pairing and the validity rules.
#include <fastrack/protocol/balancer.hpp>
#include <fastrack/testsupport/vec3_approx.hpp>

#include <gtest/gtest.h>

namespace fp = fastrack::protocol;
using fastrack::TimeNs;
using fastrack::Vec3;
using Status = fp::Validity::Status;

namespace {

constexpr TimeNs kMs = 1'000'000;

class Bus {
public:
  Bus()
      : assembler(geometry()) {}

  static fp::BalancerGeometry geometry() {
    fp::BalancerGeometry g;
    g.pivot = Vec3(0, 0, 2);
    return g;
  }

  std::optional<fastrack::PositionSample> send(TimeNs t, const fp::CanFrame& f) {
    return assembler.on_frame(t, f);
  }
  void heartbeats(TimeNs t, fp::NmtState s) {
    for (const int n : {0x11, 0x12, 0x13}) {
      send(t, fp::make_heartbeat(static_cast<std::uint8_t>(n), s));
    }
  }
  std::optional<fastrack::PositionSample> cycle(TimeNs t, std::uint32_t length) {
    send(t, fp::make_sync());
    send(t + 200'000, fp::make_tpdo2(0x11, length));
    send(t + 400'000, fp::make_tpdo2(0x12, 0));
    return send(t + 600'000, fp::make_tpdo2(0x13, 0));
  }

  fp::BalancerAssembler assembler;
};

} // namespace

TEST(BalancerAssembler, BootUpThenOperational) {
  Bus bus;
  EXPECT_FALSE(bus.assembler.all_booted());
  EXPECT_EQ(bus.assembler.state(0x11), fp::NmtState::Unknown);
  EXPECT_EQ(bus.assembler.check(0).status, Status::HeartbeatLost);
  bus.send(0, fp::make_heartbeat(0x11, fp::NmtState::BootUp));
  bus.send(0, fp::make_heartbeat(0x12, fp::NmtState::BootUp));
  EXPECT_FALSE(bus.assembler.all_booted());
  const fp::Validity v = bus.assembler.check(1);
  EXPECT_EQ(v.status, Status::HeartbeatLost);
  EXPECT_EQ(v.node, 0x13);
  bus.send(0, fp::make_heartbeat(0x13, fp::NmtState::BootUp));
  EXPECT_TRUE(bus.assembler.all_booted());
  EXPECT_EQ(bus.assembler.state(0x13), fp::NmtState::BootUp);
  EXPECT_EQ(bus.assembler.check(1).status, Status::NotOperational);
  bus.send(10 * kMs, fp::make_nmt_start());
  bus.heartbeats(12 * kMs, fp::NmtState::Operational);
  EXPECT_EQ(bus.assembler.state(0x12), fp::NmtState::Operational);
  EXPECT_EQ(bus.assembler.check(13 * kMs).status, Status::NoPosition);
}

TEST(BalancerAssembler, ThreeTpdo2AfterOneSyncMakeAPositionAtTheSyncTime) {
  Bus bus;
  bus.heartbeats(0, fp::NmtState::Operational);
  const auto p = bus.cycle(10 * kMs, 1'500'000);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->t, 10 * kMs);
  EXPECT_TRUE(p->valid);
  EXPECT_EQ(p->raw_length, 1'500'000U);
  EXPECT_TRUE(fastrack::testsupport::is_approx(p->p, Vec3(0, 0, 0.5)));
  EXPECT_EQ(bus.assembler.check(11 * kMs).status, Status::Valid);
  EXPECT_EQ(bus.assembler.counters().positions, 1U);
}

TEST(BalancerAssembler, MissingOrRepeatedTpdoGivesNoPosition) {
  Bus bus;
  bus.heartbeats(0, fp::NmtState::Operational);
  // TPDO before any SYNC: orphan.
  EXPECT_FALSE(bus.send(1 * kMs, fp::make_tpdo2(0x11, 1)));
  bus.send(10 * kMs, fp::make_sync());
  bus.send(10 * kMs, fp::make_tpdo2(0x11, 1));
  EXPECT_FALSE(bus.send(10 * kMs, fp::make_tpdo2(0x11, 2))); // repeated node
  EXPECT_FALSE(bus.send(10 * kMs, fp::make_tpdo2(0x12, 2)));
  // SYNC before the third TPDO: the cycle is lost, values do not carry over.
  bus.send(20 * kMs, fp::make_sync());
  EXPECT_FALSE(bus.send(20 * kMs, fp::make_tpdo2(0x13, 3)));
  EXPECT_FALSE(bus.send(21 * kMs, fp::make_tpdo2(0x12, 3)));
  EXPECT_TRUE(bus.send(22 * kMs, fp::make_tpdo2(0x11, 3)));
  EXPECT_EQ(bus.assembler.counters().incomplete_cycles, 1U);
  EXPECT_EQ(bus.assembler.counters().orphan_tpdos, 2U);
  // A TPDO after the cycle completed is an orphan too.
  EXPECT_FALSE(bus.send(23 * kMs, fp::make_tpdo2(0x11, 3)));
  EXPECT_EQ(bus.assembler.counters().orphan_tpdos, 3U);
}

TEST(BalancerAssembler, StaleAfterThreeSyncPeriods) {
  Bus bus;
  bus.heartbeats(0, fp::NmtState::Operational);
  ASSERT_TRUE(bus.cycle(10 * kMs, 1'000'000));
  EXPECT_TRUE(bus.assembler.check(40 * kMs).ok()); // exactly 3 periods: still fresh
  EXPECT_EQ(bus.assembler.check(41 * kMs).status, Status::Stale);
  // SYNCs with no answers do not refresh it.
  bus.send(20 * kMs, fp::make_sync());
  bus.send(30 * kMs, fp::make_sync());
  EXPECT_EQ(bus.assembler.check(41 * kMs).status, Status::Stale);
}

TEST(BalancerAssembler, HeartbeatLostAfter300ms) {
  Bus bus;
  bus.heartbeats(0, fp::NmtState::Operational);
  for (TimeNs t = 10 * kMs; t <= 400 * kMs; t += 10 * kMs) {
    if (t % (100 * kMs) == 0) {
      bus.send(t, fp::make_heartbeat(0x11, fp::NmtState::Operational));
      bus.send(t, fp::make_heartbeat(0x12, fp::NmtState::Operational));
      // 0x13 fell silent after t = 0
    }
    const auto p = bus.cycle(t, 1'000'000);
    ASSERT_TRUE(p);
    EXPECT_EQ(p->valid, t + 600'000 <= 300 * kMs) << t;
  }
  const fp::Validity v = bus.assembler.check(400 * kMs);
  EXPECT_EQ(v.status, Status::HeartbeatLost);
  EXPECT_EQ(v.node, 0x13);
  EXPECT_STREQ(fp::to_string(v.status), "heartbeat lost");
}

TEST(BalancerAssembler, NodeLeavingOperationalInvalidatesNamingIt) {
  Bus bus;
  bus.heartbeats(0, fp::NmtState::Operational);
  ASSERT_TRUE(bus.cycle(10 * kMs, 1'000'000)->valid);
  bus.send(15 * kMs, fp::make_heartbeat(0x12, fp::NmtState::PreOperational));
  const fp::Validity v = bus.assembler.check(16 * kMs);
  EXPECT_EQ(v.status, Status::NotOperational);
  EXPECT_EQ(v.node, 0x12);
  EXPECT_FALSE(bus.cycle(20 * kMs, 1'000'000)->valid);
  bus.send(25 * kMs, fp::make_heartbeat(0x12, fp::NmtState::Stopped));
  EXPECT_EQ(bus.assembler.state(0x12), fp::NmtState::Stopped);
}

TEST(BalancerAssembler, OtherTrafficIsIgnored) {
  Bus bus;
  bus.heartbeats(0, fp::NmtState::Operational);
  bus.send(5 * kMs, fp::make_sync());
  fp::CanFrame other = fp::make_tpdo2(0x21, 5); // a node that is not ours
  EXPECT_FALSE(bus.send(6 * kMs, other));
  fp::CanFrame ext = fp::make_tpdo2(0x11, 5);
  ext.extended = true;
  EXPECT_FALSE(bus.send(6 * kMs, ext));
  EXPECT_EQ(bus.assembler.counters().other_frames, 2U);
}
