// Cardan kinematics (wire.md §2) and the CANopen frame builders.
#include <fastrack/protocol/balancer.hpp>
#include <fastrack/testsupport/vec3_approx.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace fp = fastrack::protocol;
using fastrack::Vec3;
using fastrack::testsupport::is_approx;

TEST(Cardan, AnglesAreSignedInMinus180To180) {
  EXPECT_DOUBLE_EQ(fp::counts_to_angle(0, 65536), 0.0);
  EXPECT_DOUBLE_EQ(fp::counts_to_angle(16384, 65536), std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(fp::counts_to_angle(32768, 65536), std::numbers::pi);  // +180° included
  EXPECT_LT(fp::counts_to_angle(32769, 65536), -std::numbers::pi + 1e-3); // just above −180°
  EXPECT_DOUBLE_EQ(fp::counts_to_angle(65535, 65536), -2 * std::numbers::pi / 65536);
  EXPECT_DOUBLE_EQ(fp::counts_to_angle(65536 + 16384, 65536), std::numbers::pi / 2);
  EXPECT_EQ(fp::angle_to_counts(-2 * std::numbers::pi / 65536, 65536), 65535U);
  EXPECT_EQ(fp::angle_to_counts(std::numbers::pi / 2, 4096), 1024U);
}

TEST(Cardan, AxesFollowTheGimbal) {
  fp::BalancerGeometry g;
  g.pivot = Vec3(0.1, 0.2, 2.0);
  // Zero angles: the wire hangs straight down.
  EXPECT_TRUE(is_approx(fp::cardan_position(g, 1'500'000, 0, 0), Vec3(0.1, 0.2, 0.5)));
  // α = +90° about X swings the wire to +Y; β = +90° about Y swings it to −X.
  EXPECT_TRUE(is_approx(fp::cardan_position(g, 1'000'000, 16384, 0), Vec3(0.1, 1.2, 2.0), 1e-12));
  EXPECT_TRUE(is_approx(fp::cardan_position(g, 1'000'000, 0, 16384), Vec3(-0.9, 0.2, 2.0), 1e-12));
  g.length_offset = 0.25;
  EXPECT_TRUE(is_approx(fp::cardan_position(g, 1'000'000, 0, 0), Vec3(0.1, 0.2, 0.75)));
}

TEST(Cardan, MatchesABroadSample) {
  // broad/01…/can.log at 1700000000.010000 and truth.csv at .0105 (pivot from its station.toml).
  fp::BalancerGeometry g;
  g.pivot = Vec3(-0.2926, -0.3895, 2.7199);
  const Vec3 p = fp::cardan_position(g, 0x0016D9C0, 0x0000FEBF, 0x0000FF96);
  EXPECT_LT((p - Vec3(-0.277383, -0.435611, 1.223122)).norm(), 0.5e-3);
}

TEST(Cardan, InverseRoundTripsToTheEncoderResolution) {
  fp::BalancerGeometry g;
  g.pivot = Vec3(-0.3, -0.4, 2.7);
  g.length_offset = 0.05;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 p(u(rng), u(rng), 1.0 + 0.8 * u(rng));
    const fp::BalancerRaw raw = fp::cardan_inverse(g, p);
    const Vec3 q = fp::cardan_position(g, raw);
    // 1 count of 65536 at ≤ 3.1 m is ≤ 0.3 mm per axis; 1 µm of length.
    EXPECT_LT((q - p).norm(), 0.5e-3) << p.x() << ' ' << p.y() << ' ' << p.z();
    EXPECT_EQ(fp::cardan_inverse(g, q).length_um, raw.length_um);
  }
  EXPECT_THROW(fp::cardan_inverse(g, g.pivot), std::domain_error);
  g.length_offset = 10.0; // would need a negative encoder length
  EXPECT_THROW(fp::cardan_inverse(g, Vec3(0, 0, 0)), std::domain_error);
}

TEST(BalancerFrames, BuildersFollowWireMd) {
  const fp::CanFrame sync = fp::make_sync();
  EXPECT_EQ(sync.id, 0x080U);
  EXPECT_EQ(sync.dlc, 0);
  const fp::CanFrame nmt = fp::make_nmt_start();
  EXPECT_EQ(nmt.id, 0x000U);
  EXPECT_EQ(nmt.dlc, 2);
  EXPECT_EQ(nmt.data[0], 0x01);
  EXPECT_EQ(nmt.data[1], 0x00);
  EXPECT_EQ(fp::make_nmt_start(0x12).data[1], 0x12);
  const fp::CanFrame hb = fp::make_heartbeat(0x13, fp::NmtState::Operational);
  EXPECT_EQ(hb.id, 0x713U);
  EXPECT_EQ(hb.dlc, 1);
  EXPECT_EQ(hb.data[0], 0x05);
  const fp::CanFrame pdo = fp::make_tpdo2(0x11, 0x0001E240);
  EXPECT_EQ(pdo.id, 0x291U);
  EXPECT_EQ(pdo.dlc, 4);
  EXPECT_EQ(pdo.data[0], 0x40); // little-endian
  EXPECT_EQ(pdo.data[1], 0xE2);
  EXPECT_EQ(pdo.data[2], 0x01);
  EXPECT_EQ(pdo.data[3], 0x00);
}
