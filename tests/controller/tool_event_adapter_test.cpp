#include "tool_event_adapter.hpp"

#include <gtest/gtest.h>

namespace fastrack::controller {
namespace {

TEST(ControllerToolEventAdapter, StatusKeepsTheBitsTheInterlockGatesOn) {
  toolctl::ToolStatus in;
  in.t = 123;
  in.word = 0x0013;
  in.ready = true;
  in.running = false;
  in.fault = true;
  in.pset_active = 7;
  const interlock::ToolStatus out = to_interlock(in);
  EXPECT_EQ(out.t, 123);
  EXPECT_TRUE(out.ready);
  EXPECT_FALSE(out.running);
  EXPECT_TRUE(out.fault);
  EXPECT_EQ(out.pset_active, 7);
  in.running = true;
  in.fault = false;
  EXPECT_TRUE(to_interlock(in).running);
  EXPECT_FALSE(to_interlock(in).fault);
}

TEST(ControllerToolEventAdapter, ReadbackCarriesWhatWasWrittenAndWhatWasRead) {
  toolctl::ToolPsetReadback in;
  in.t = 55;
  in.bolt = 3;
  in.sequence_index = 2;
  in.pset = 12;
  in.torque_cnm = 2500;
  in.pset_active = 12;
  in.torque_readback_cnm = 2499;
  const interlock::PsetReadback out = to_interlock(in);
  EXPECT_EQ(out.t, 55);
  EXPECT_EQ(out.sequence_index, 2);
  EXPECT_EQ(out.pset, 12);
  EXPECT_EQ(out.torque_cnm, 2500);
  EXPECT_EQ(out.pset_active, 12);
  EXPECT_EQ(out.torque_readback_cnm, 2499);
}

TEST(ControllerToolEventAdapter, ResultCarriesOutcomeTorqueAngleAndPset) {
  toolctl::ToolResult in;
  in.t = 99;
  in.result_seq = 41;
  in.ok = false;
  in.torque_status = 0;
  in.angle_status = 2;
  in.final_torque_cnm = -150;
  in.final_angle_ddeg = 3605;
  in.result_pset = 9;
  const interlock::ToolResult out = to_interlock(in);
  EXPECT_EQ(out.t, 99);
  EXPECT_EQ(out.result_seq, 41u);
  EXPECT_FALSE(out.ok);
  EXPECT_EQ(out.torque_status, 0);
  EXPECT_EQ(out.angle_status, 2);
  EXPECT_EQ(out.final_torque_cnm, -150);
  EXPECT_EQ(out.final_angle_ddeg, 3605);
  EXPECT_EQ(out.pset, 9);
  in.ok = true;
  EXPECT_TRUE(to_interlock(in).ok);
}

} // namespace
} // namespace fastrack::controller
