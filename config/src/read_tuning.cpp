// [calibration], [tracker], [interlock]: optional tuning, each key defaulting
// to the value in station.hpp.
#include "sections.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace fastrack::config::detail {

namespace {

// fusion::tracker_names() (fusion/tracker.hpp); config does not link fusion.
constexpr std::array<std::string_view, 4> kTrackers{"imu-mag", "kf-fuzzy", "kfpf", "ekf"};

void require_positive_gains(const SectionReader& section, std::string_view key, const Vec3& gain) {
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(gain[i] > 0.0)) {
      section.fail(key, "expected gains > 0, found " + show(gain[i]) + " at element " +
                            std::to_string(i));
    }
  }
}

double determinant(const std::array<double, 9>& m) {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
         m[2] * (m[3] * m[7] - m[4] * m[6]);
}

} // namespace

void read_calibration(SectionReader section, CalibrationConfig& calibration) {
  section.get("accel_gain", calibration.accel_gain);
  require_positive_gains(section, "accel_gain", calibration.accel_gain);
  section.get("accel_bias", calibration.accel_bias);
  section.get("accel_misalignment", calibration.accel_misalignment);
  // The model is inverted to correct a reading (Ch. 3): it must not be singular.
  if (const double det = determinant(calibration.accel_misalignment); !(std::abs(det) > 1e-6)) {
    section.fail("accel_misalignment",
                 "expected an invertible 3x3 matrix (row-major), found determinant " + show(det));
  }
  section.get("gyro_gain", calibration.gyro_gain);
  require_positive_gains(section, "gyro_gain", calibration.gyro_gain);
  section.get("gyro_bias", calibration.gyro_bias);
  section.finish();
}

void read_tracker(SectionReader section, const ImuConfig& imu, TrackerConfig& tracker) {
  section.get("name", tracker.name);
  if (std::find(kTrackers.begin(), kTrackers.end(), tracker.name) == kTrackers.end()) {
    section.fail("name", "expected one of \"imu-mag\", \"kf-fuzzy\", \"kfpf\", \"ekf\", found \"" +
                             tracker.name + "\"");
  }
  section.get("particles", tracker.particles);
  require_range(section, "particles", tracker.particles, 1, 100000);
  section.get("use_magnetometer", tracker.use_magnetometer);
  // The IMU + magnetometer system (Ch. 4) needs the field in every sample.
  const bool needs_mag = tracker.use_magnetometer || tracker.name == "imu-mag";
  if (needs_mag && imu.packet != "CB") {
    section.fail(tracker.name == "imu-mag" ? "name" : "use_magnetometer",
                 "the magnetometer is needed, but imu.packet = \"" + imu.packet +
                     "\" carries none (use \"CB\")");
  }
  section.get("seed", tracker.seed);
  section.finish();
}

void read_interlock(SectionReader section, InterlockConfig& interlock) {
  section.get("imu_stale_ms", interlock.imu_stale_ms);
  require_positive(section, "imu_stale_ms", interlock.imu_stale_ms, "ms");
  section.get("balancer_stale_ms", interlock.balancer_stale_ms);
  require_positive(section, "balancer_stale_ms", interlock.balancer_stale_ms, "ms");
  section.get("tool_stale_ms", interlock.tool_stale_ms);
  require_positive(section, "tool_stale_ms", interlock.tool_stale_ms, "ms");
  section.get("nok_retries", interlock.nok_retries);
  require_range(section, "nok_retries", interlock.nok_retries, 0, 100);
  section.get("rework_pset", interlock.rework_pset);
  require_range(section, "rework_pset", interlock.rework_pset, 0, 999); // PSET_SELECT; 0 none
  section.get("resume_open_cycle", interlock.resume_open_cycle);
  section.get("watchdog_period_ms", interlock.watchdog_period_ms);
  // wire.md §3: WATCHDOG is incremented at least every 250 ms (1 s timeout).
  if (!(interlock.watchdog_period_ms > 0.0 && interlock.watchdog_period_ms <= 250.0)) {
    section.fail("watchdog_period_ms",
                 "expected a period in (0, 250] ms (the tool controller's watchdog expects an "
                 "increment at least every 250 ms), found " +
                     show(interlock.watchdog_period_ms));
  }
  section.get("enable_exit_factor", interlock.enable_exit_factor);
  // 1 = no hysteresis; beyond 3× the widened shape of one bolt reaches far past its own.
  if (!(interlock.enable_exit_factor >= 1.0 && interlock.enable_exit_factor <= 3.0)) {
    section.fail("enable_exit_factor", "expected a factor of the tolerance in [1, 3], found " +
                                           show(interlock.enable_exit_factor));
  }
  section.get("enable_exit_dwell_ms", interlock.enable_exit_dwell_ms);
  // The dwell is how long a tip outside the tolerance keeps the tool enabled: it must not
  // be long enough for an operator to reach another bolt (issue 12: at most a few 100 ms).
  if (!(interlock.enable_exit_dwell_ms >= 0.0 && interlock.enable_exit_dwell_ms <= 500.0)) {
    section.fail("enable_exit_dwell_ms",
                 "expected a dwell in [0, 500] ms, found " + show(interlock.enable_exit_dwell_ms));
  }
  section.get("modbus_clear_exchanges", interlock.modbus_clear_exchanges);
  require_range(section, "modbus_clear_exchanges", interlock.modbus_clear_exchanges, 1, 10000);
  section.finish();
}

} // namespace fastrack::config::detail
