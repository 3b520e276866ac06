// CanFrame <-> Linux struct can_frame.
#include <fastrack/protocol/can_frame.hpp>

#include <gtest/gtest.h>

#include <linux/can.h>

using fastrack::protocol::CanFrame;

TEST(CanFrame, StandardFrameToLinuxAndBack) {
  CanFrame f;
  f.id = 0x291;
  f.dlc = 4;
  f.data = {0x40, 0xE2, 0x01, 0x00, 0xAA, 0xAA, 0xAA, 0xAA}; // bytes past dlc are not sent
  can_frame raw{};
  fastrack::protocol::to_linux(f, raw);
  EXPECT_EQ(raw.can_id, 0x291U);
  EXPECT_EQ(raw.can_dlc, 4);
  EXPECT_EQ(raw.data[0], 0x40);
  EXPECT_EQ(raw.data[4], 0x00);
  const CanFrame back = fastrack::protocol::from_linux(raw);
  EXPECT_EQ(back, f);
  EXPECT_EQ(back.data[4], 0x00);
}

TEST(CanFrame, FlagsMapToTheTopBitsOfCanId) {
  CanFrame ext;
  ext.id = 0x12345678;
  ext.extended = true;
  ext.dlc = 1;
  ext.data[0] = 9;
  EXPECT_EQ(fastrack::protocol::to_linux_bytes(ext)[3] & 0x80, 0x80); // EFF, little-endian id
  can_frame raw{};
  fastrack::protocol::to_linux(ext, raw);
  EXPECT_EQ(raw.can_id, 0x12345678U | CAN_EFF_FLAG);

  CanFrame rtr;
  rtr.id = 0x123;
  rtr.rtr = true;
  rtr.dlc = 5;
  fastrack::protocol::to_linux(rtr, raw);
  EXPECT_EQ(raw.can_id, 0x123U | CAN_RTR_FLAG);
  EXPECT_EQ(raw.can_dlc, 5);
  EXPECT_EQ(fastrack::protocol::from_linux(raw), rtr);

  CanFrame err;
  err.id = 0x80; // CAN_ERR_BUSOFF... class bits
  err.error = true;
  err.dlc = 8;
  fastrack::protocol::to_linux(err, raw);
  EXPECT_EQ(raw.can_id, 0x80U | CAN_ERR_FLAG);
  const CanFrame e2 = fastrack::protocol::from_linux(raw);
  EXPECT_TRUE(e2.error);
  EXPECT_FALSE(e2.extended);
  EXPECT_EQ(e2, err);

  EXPECT_EQ(fastrack::protocol::from_linux_bytes(fastrack::protocol::to_linux_bytes(ext)), ext);
}

TEST(CanFrame, EqualityComparesOnlyTheSentBytes) {
  CanFrame a;
  a.id = 0x80;
  CanFrame b = a;
  b.data[3] = 7; // dlc 0: not part of the frame
  EXPECT_EQ(a, b);
  b.dlc = 4;
  EXPECT_NE(a, b);
  a.dlc = 4;
  a.data[3] = 7;
  EXPECT_EQ(a, b);
  a.extended = true;
  EXPECT_NE(a, b);
}

TEST(CanFrame, OverlongLinuxLengthIsClamped) {
  can_frame raw{};
  raw.can_id = 0x100;
  raw.can_dlc = 15;
  EXPECT_EQ(fastrack::protocol::from_linux(raw).dlc, 8);
}
