// to_station_model(): the estimators see the station file's geometry.
#include "station_test_util.hpp"

#include <fastrack/config/station_model.hpp>

#include <gtest/gtest.h>

namespace fastrack::config::test {
namespace {

TEST(ConfigStationModel, ThesisTestbedInFusionTypes) {
  const Station station = load_station(stations_dir() / "thesis_testbed.toml");
  const fusion::StationModel model = to_station_model(station);
  EXPECT_DOUBLE_EQ(model.gravity, 9.8036);
  EXPECT_TRUE(model.tip_offset.isApprox(Eigen::Vector3d(0.160, 0.0, -0.040)));
  EXPECT_DOUBLE_EQ(model.imu_rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(model.position_max_error, 0.007);
  EXPECT_DOUBLE_EQ(model.position_period_s, 0.010);
  EXPECT_TRUE(model.imu_to_tool.isApprox(Eigen::Quaterniond::Identity()));
  ASSERT_TRUE(model.holder.has_value());
  EXPECT_TRUE(model.holder->tip.isApprox(Eigen::Vector3d(0.25, -0.30, 0.10)));
  // 30° about the tool y-axis: the tool z-axis leans by 30° from vertical
  const Eigen::Vector3d z = model.holder->orientation * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(std::acos(z.z()) * 180.0 / 3.14159265358979323846, 30.0, 1e-9);
  ASSERT_EQ(model.bolts.size(), 8u);
  EXPECT_EQ(model.bolts[3].id, "B4");
  EXPECT_TRUE(model.bolts[3].position.isApprox(Eigen::Vector3d(-0.30, -0.44, 0.0)));
  EXPECT_DOUBLE_EQ(model.bolts[3].radius, 0.012);
  EXPECT_DOUBLE_EQ(model.bolts[3].angle_deg, 10.0);
  EXPECT_EQ(model.sequence, (std::vector<int>{0, 3, 4, 5, 6}));
}

TEST(ConfigStationModel, MountingQuaternionIsScalarFirst) {
  Station station = parse_station(kBaseStation, "base.toml");
  station.imu.mounting = {0.7071067811865476, 0.0, 0.0, 0.7071067811865476}; // 90° about z
  station.bolts[1].axis = {0.0, -0.6, 0.8};
  const fusion::StationModel model = to_station_model(station);
  const Eigen::Vector3d x = model.imu_to_tool * Eigen::Vector3d::UnitX();
  EXPECT_TRUE(x.isApprox(Eigen::Vector3d::UnitY(), 1e-12)) << x.transpose();
  EXPECT_TRUE(model.bolts[1].axis.isApprox(Eigen::Vector3d(0.0, -0.6, 0.8)));
  EXPECT_DOUBLE_EQ(model.bolts[1].radius, 0.006); // a cylinder's radius
  EXPECT_FALSE(
      to_station_model(
          parse_station(read_text(broad_dir() / "01_undisturbed_slow_rotation_A" / "station.toml"),
                        "broad.toml"))
          .holder.has_value());
}

} // namespace
} // namespace fastrack::config::test
