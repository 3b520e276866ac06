// 3DM-GX2 packets: lengths, checksum, every encoder against its decoder and the layout.
#include <fastrack/protocol/gx2.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace gx2 = fastrack::gx2;

namespace {

gx2::Gx2Sample sample_cb() {
  gx2::Gx2Sample s;
  s.command = gx2::AccelRateMag;
  s.accel_g = {0.01F, -0.5F, 1.0F};
  s.rate_rads = {0.25F, -1.5F, 3.0F};
  s.mag_gauss = {0.2F, -0.1F, 0.45F};
  s.timer = 0xFFFFFF00U;
  return s;
}

} // namespace

TEST(Gx2Packet, ReplyAndRequestLengthsFollowTheTable) {
  EXPECT_EQ(gx2::reply_length(0xC1), 31U);
  EXPECT_EQ(gx2::reply_length(0xC2), 31U);
  EXPECT_EQ(gx2::reply_length(0xCB), 43U);
  EXPECT_EQ(gx2::reply_length(0xC4), 8U);
  EXPECT_EQ(gx2::reply_length(0xCD), 19U);
  EXPECT_EQ(gx2::reply_length(0xE9), 7U);
  EXPECT_EQ(gx2::reply_length(0xEA), 20U);
  EXPECT_EQ(gx2::reply_length(0xFA), 0U);
  EXPECT_EQ(gx2::reply_length(0x75), 0U);
  EXPECT_EQ(gx2::request_length(0xC4), 4U);
  EXPECT_EQ(gx2::request_length(0xCD), 5U);
  EXPECT_EQ(gx2::request_length(0xEA), 2U);
  for (const int c : {0xC1, 0xC2, 0xCB, 0xFA, 0xE9}) {
    EXPECT_EQ(gx2::request_length(static_cast<std::uint8_t>(c)), 1U) << c;
  }
  EXPECT_EQ(gx2::request_length(0x75), 0U);
}

TEST(Gx2Packet, ChecksumIsTheSumModulo65536) {
  std::vector<std::uint8_t> bytes(300, 0xFF); // 300 * 255 = 76500 -> 76500 - 65536
  EXPECT_EQ(gx2::checksum(bytes), 76500 - 65536);
  EXPECT_EQ(gx2::checksum({}), 0);
}

TEST(Gx2Packet, CbLayoutIsBigEndianWithTrailingChecksum) {
  const gx2::Gx2Sample s = sample_cb();
  const gx2::CbPacket p = gx2::encode_cb(s);
  EXPECT_EQ(p[0], 0xCB);
  // 1.0f = 0x3F800000 at offset 9 (accel z)
  EXPECT_EQ(p[9], 0x3F);
  EXPECT_EQ(p[10], 0x80);
  EXPECT_EQ(p[11], 0x00);
  EXPECT_EQ(p[12], 0x00);
  // timer at 37, MSB first
  EXPECT_EQ(p[37], 0xFF);
  EXPECT_EQ(p[40], 0x00);
  const std::uint16_t sum = gx2::checksum(std::span<const std::uint8_t>(p.data(), 41));
  EXPECT_EQ(p[41], sum >> 8);
  EXPECT_EQ(p[42], sum & 0xFF);
  EXPECT_TRUE(gx2::checksum_ok(p));
}

TEST(Gx2Packet, CbRoundTrip) {
  const gx2::Gx2Sample s = sample_cb();
  const auto d = gx2::decode_sample(gx2::encode_cb(s));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->command, gx2::AccelRateMag);
  EXPECT_EQ(d->accel_g, s.accel_g);
  EXPECT_EQ(d->rate_rads, s.rate_rads);
  EXPECT_EQ(d->mag_gauss, s.mag_gauss);
  EXPECT_EQ(d->timer, s.timer);
}

TEST(Gx2Packet, C2RoundTripHasNanMagnetometer) {
  const gx2::Gx2Sample s = sample_cb();
  const gx2::C2Packet p = gx2::encode_c2(s);
  EXPECT_EQ(p[0], 0xC2);
  EXPECT_EQ(gx2::read_u32(p, 25), s.timer);
  const auto d = gx2::decode_sample(p);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->command, gx2::AccelRate);
  EXPECT_EQ(d->accel_g, s.accel_g);
  EXPECT_EQ(d->rate_rads, s.rate_rads);
  EXPECT_TRUE(std::isnan(d->mag_gauss[0]) && std::isnan(d->mag_gauss[1]) &&
              std::isnan(d->mag_gauss[2]));
}

TEST(Gx2Packet, OtherRepliesRoundTrip) {
  const gx2::Gx2RawCounts raw{{100.0F, 32768.0F, 65535.0F}, {1.0F, 2.0F, 3.0F}, 12345U};
  const auto c1 = gx2::decode_c1(gx2::encode_c1(raw));
  ASSERT_TRUE(c1);
  EXPECT_EQ(c1->accel, raw.accel);
  EXPECT_EQ(c1->rate, raw.rate);
  EXPECT_EQ(c1->timer, raw.timer);

  const gx2::C4Packet echo = gx2::encode_continuous_echo(0xCB, 0x01020304U);
  EXPECT_EQ(echo[1], 0xCB);
  EXPECT_EQ(echo[2], 0x01);
  EXPECT_EQ(echo[5], 0x04);
  const auto e = gx2::decode_continuous_echo(echo);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->command, 0xCB);
  EXPECT_EQ(e->timer, 0x01020304U);

  const auto b = gx2::decode_gyro_bias(gx2::encode_gyro_bias({0.001F, -0.002F, 0.003F}, 77U));
  ASSERT_TRUE(b);
  EXPECT_EQ(b->bias_rads, (std::array<float, 3>{0.001F, -0.002F, 0.003F}));
  EXPECT_EQ(b->timer, 77U);

  const auto v = gx2::decode_firmware_version(gx2::encode_firmware_version(1905U));
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, 1905U);

  const auto id = gx2::decode_device_identifier(gx2::encode_device_identifier(2, "3DM-GX2"));
  ASSERT_TRUE(id);
  EXPECT_EQ(id->selector, 2);
  EXPECT_EQ(id->text, "3DM-GX2         ");
  EXPECT_THROW(gx2::encode_device_identifier(1, "seventeen chars!!"), std::invalid_argument);
}

TEST(Gx2Packet, RequestsHaveTheConfirmationBytes) {
  EXPECT_EQ(gx2::encode_continuous_request(0xCB),
            (std::array<std::uint8_t, 4>{0xC4, 0xC1, 0x29, 0xCB}));
  EXPECT_EQ(gx2::encode_gyro_bias_request(0x2710),
            (std::array<std::uint8_t, 5>{0xCD, 0xC1, 0x29, 0x27, 0x10}));
  EXPECT_EQ(gx2::encode_device_identifier_request(1), (std::array<std::uint8_t, 2>{0xEA, 1}));
}

TEST(Gx2Packet, DecodersRejectBadChecksumLengthOrKind) {
  gx2::CbPacket p = gx2::encode_cb(sample_cb());
  EXPECT_FALSE(gx2::decode_c1(p)); // right checksum, wrong kind
  EXPECT_FALSE(gx2::decode_sample(std::span<const std::uint8_t>(p.data(), 42)));
  p[5] ^= 0x01;
  EXPECT_FALSE(gx2::checksum_ok(p));
  EXPECT_FALSE(gx2::decode_sample(p));
  EXPECT_FALSE(gx2::decode_sample({}));
}

TEST(Gx2Packet, DecodesARecordedBroadPacket) {
  // First packet of broad/01_undisturbed_slow_rotation_A/imu.log.
  const char* hex = "CBBCC54CADBD17AF663F817876BA8B8BC1BB8B9A653BAE8BFA3B11E33F3E2203F7BEC44A3FB9B0"
                    "0000145C";
  std::vector<std::uint8_t> bytes;
  for (const char* c = hex; c[0] != 0 && c[1] != 0; c += 2) {
    bytes.push_back(static_cast<std::uint8_t>(std::stoi(std::string(c, 2), nullptr, 16)));
  }
  ASSERT_EQ(bytes.size(), 43U);
  const auto s = gx2::decode_sample(bytes);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->accel_g[2], 1.011489, 1e-6); // 0x3F817876: resting, z up
  EXPECT_EQ(s->timer, 0xB9B00000U);
}

TEST(Gx2Packet, WireTimeIsTenBitsPerByte) {
  EXPECT_EQ(gx2::wire_time_ns(43, 460800), 933'159);
  EXPECT_EQ(gx2::wire_time_ns(1, 115200), 86'805);
  EXPECT_THROW(gx2::wire_time_ns(1, 0), std::invalid_argument);
}
