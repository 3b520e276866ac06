// The station's [calibration] reaches the estimation: ImuCorrection inverts the
// models `fastrack calibrate` fits, and every tracker from make_tracker sees the
// samples through it (a calibrated gyro gain is really used).
#include "../fusion_kfpf/synthetic_motion.hpp"

#include <fastrack/core/units.hpp>
#include <fastrack/fusion/calibration/imu_correction.hpp>
#include <fastrack/fusion/tracker.hpp>

#include <gtest/gtest.h>

namespace fastrack::fusion {
namespace {

// A sensor off by a few percent: what the correction must undo.
ImuCorrection distorted_sensor() {
  ImuCorrection c;
  c.accel_gain = {1.03, 0.97, 1.02};
  c.accel_bias = {0.12, -0.08, 0.05};
  c.accel_misalignment << 1.0, 0.01, -0.005, 0.0, 1.0, 0.008, 0.0, 0.0, 1.0;
  c.gyro_gain = {1.05, 0.95, 1.06};
  c.gyro_bias = {0.003, -0.002, 0.004};
  c.gyro_range = 300.0 * kRadPerDeg;
  return c;
}

// The raw reading of the true values under the correction's model: S = G·(T⁻¹A) + B,
// ω_meas = GG·ω + GB.
ImuSample measure(const ImuCorrection& c, const ImuSample& truth) {
  ImuSample raw = truth;
  raw.accel =
      to_vec3(c.accel_gain.cwiseProduct(c.accel_misalignment.inverse() * to_eigen(truth.accel)) +
              c.accel_bias);
  raw.gyro = to_vec3(c.gyro_gain.cwiseProduct(to_eigen(truth.gyro)) + c.gyro_bias);
  return raw;
}

TEST(ImuCorrection, UndoesTheSensorModelItWasFittedFor) {
  const ImuCorrection c = distorted_sensor();
  ImuSample truth;
  truth.accel = {0.4, -9.7, 1.3};
  truth.gyro = {0.5, -1.2, 0.3};
  truth.mag = {0.2, 0.1, -0.4};
  const ImuSample back = c.apply(measure(c, truth));
  EXPECT_LT((to_eigen(back.accel) - to_eigen(truth.accel)).norm(), 1e-12);
  EXPECT_LT((to_eigen(back.gyro) - to_eigen(truth.gyro)).norm(), 1e-12);
  EXPECT_EQ(to_eigen(back.mag), to_eigen(truth.mag));
  EXPECT_FALSE(c.is_identity());
  EXPECT_TRUE(ImuCorrection{}.is_identity());
}

TEST(ImuCorrection, AClippedGyroAxisStaysOnTheRange) {
  const ImuCorrection c = distorted_sensor();
  const Eigen::Vector3d raw(c.gyro_range, -c.gyro_range, 0.5);
  const Eigen::Vector3d out = c.gyro(raw);
  EXPECT_EQ(out.x(), c.gyro_range);
  EXPECT_EQ(out.y(), -c.gyro_range);
  EXPECT_NEAR(out.z(), (0.5 - c.gyro_bias.z()) / c.gyro_gain.z(), 1e-15);
}

struct TrackErrors {
  double orientation_deg = 0.0;
  double tip_mm = 0.0;
};

// The worst orientation and tip error of a tracker on the motion's samples, each IMU
// sample passed through `sensor` (the raw reading), after the rest.
TrackErrors track(const StationModel& station, const test::SyntheticMotion& m,
                  const test::SampleStream& samples, const ImuCorrection* sensor) {
  auto tracker = make_tracker("kfpf", station, TrackerOptions{});
  TrackerInit init;
  init.mode = InitMode::Known;
  init.orientation = m.orientation(0.0);
  init.position = m.position(0.0);
  tracker->reset(init);
  TrackErrors worst;
  std::size_t j = 0;
  for (const ImuSample& s : samples.imu) {
    while (j < samples.positions.size() && samples.positions[j].t <= s.t) {
      tracker->update_position(samples.positions[j++]);
    }
    tracker->update_imu(sensor != nullptr ? measure(*sensor, s) : s);
    const double t = seconds(s.t);
    const TrackState& st = tracker->state();
    if (t < m.rest_s || !st.valid) {
      continue;
    }
    const Eigen::Quaterniond q = m.orientation(t);
    worst.orientation_deg =
        std::max(worst.orientation_deg, to_eigen(st.orientation).angularDistance(q) * kDegPerRad);
    const Eigen::Vector3d tip = m.position(t) + q * station.tip_offset;
    worst.tip_mm = std::max(worst.tip_mm, (to_eigen(st.tip) - tip).norm() * 1e3);
  }
  return worst;
}

TEST(ImuCorrection, MakeTrackerAppliesTheStationsCalibration) {
  const test::SyntheticMotion m;
  const auto samples = test::make_samples(m, 20.0, 31);
  StationModel station;
  station.gravity = m.gravity;
  station.tip_offset = {0.165, 0.0, -0.04};
  station.imu_rate_hz = m.imu_rate_hz;
  const ImuCorrection sensor = distorted_sensor();

  const TrackErrors ideal = track(station, m, samples, nullptr);
  const TrackErrors raw = track(station, m, samples, &sensor); // the calibration not given
  station.imu_correction = sensor;
  const TrackErrors calibrated = track(station, m, samples, &sensor);
  // Calibrated, the distorted sensor tracks as the ideal one does; uncalibrated it
  // does not (5 % of gyro gain on ±0.8 rad of yaw is 2°).
  EXPECT_NEAR(calibrated.orientation_deg, ideal.orientation_deg, 0.1);
  EXPECT_NEAR(calibrated.tip_mm, ideal.tip_mm, 0.5);
  EXPECT_GT(raw.orientation_deg, ideal.orientation_deg + 1.0)
      << "ideal " << ideal.orientation_deg << "°, raw " << raw.orientation_deg << "°";
}

} // namespace
} // namespace fastrack::fusion
