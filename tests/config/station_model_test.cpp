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

// [calibration] reaches the estimators: every tracker from make_tracker sees the samples
// through the model's correction (fusion/calibration/imu_correction.hpp).
TEST(ConfigStationModel, CalibrationBecomesTheSamplesCorrection) {
  Station station = parse_station(kBaseStation, "base.toml");
  EXPECT_TRUE(to_station_model(station).imu_correction.is_identity());
  station.calibration.accel_gain = {1.02, 0.99, 1.01};
  station.calibration.accel_bias = {0.1, -0.2, 0.05};
  station.calibration.accel_misalignment = {1, 0.01, 0, 0, 1, -0.02, 0, 0, 1};
  station.calibration.gyro_gain = {1.003, 0.998, 1.004};
  station.calibration.gyro_bias = {0.001, -0.002, 0.003};
  const fusion::ImuCorrection c = to_station_model(station).imu_correction;
  EXPECT_FALSE(c.is_identity());
  EXPECT_DOUBLE_EQ(c.accel_misalignment(0, 1), 0.01); // row-major
  EXPECT_DOUBLE_EQ(c.accel_misalignment(1, 2), -0.02);
  EXPECT_NEAR(c.gyro_range, station.imu.gyro_range_dps * 3.14159265358979323846 / 180.0, 1e-12);
  // A = T·((S − B)/G), ω = (ω_meas − GB)/GG.
  const Eigen::Vector3d s(0.5, -9.6, 1.0);
  const Eigen::Vector3d scaled((0.5 - 0.1) / 1.02, (-9.6 + 0.2) / 0.99, (1.0 - 0.05) / 1.01);
  const Eigen::Vector3d a(scaled.x() + 0.01 * scaled.y(), scaled.y() - 0.02 * scaled.z(),
                          scaled.z());
  EXPECT_LT((c.accel(s) - a).norm(), 1e-12);
  EXPECT_LT((c.gyro(Eigen::Vector3d(0.1, 0.2, 0.3)) -
             Eigen::Vector3d(0.099 / 1.003, 0.202 / 0.998, 0.297 / 1.004))
                .norm(),
            1e-12);
}

} // namespace
} // namespace fastrack::config::test
