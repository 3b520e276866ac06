// Synthetic IMU signals for the detector tests: each scenario of Fig. 5-5 and
// its look-alikes, sampled at a fixed rate with seeded noise.
#pragma once

#include <fastrack/fusion/types.hpp>

#include <Eigen/Core>

#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

namespace fastrack::fusion::test {

inline constexpr double kG = 9.8036;
inline constexpr double kPi = std::numbers::pi;
/// Ripple of the motor current in the field while the tool runs (Fig. 4-3), Hz.
inline constexpr double kMotorHz = 47.0;

struct Signal {
  double rate_hz = 100.0;
  std::mt19937_64 rng{1};
  std::normal_distribution<double> accel_noise{0.0, 0.02};
  std::normal_distribution<double> gyro_noise{0.0, 0.003};
  std::vector<ImuSample> samples;
  TimeNs t = 0;

  /// Appends `duration` seconds; `f(time, sample)` fills accel/gyro/mag before noise is added.
  void add(double duration, const std::function<void(double, ImuSample&)>& f) {
    const int n = static_cast<int>(std::lround(duration * rate_hz));
    for (int i = 0; i < n; ++i) {
      ImuSample s;
      s.t = t;
      s.seq = samples.size();
      s.accel = Eigen::Vector3d(0, 0, kG);
      s.mag = Eigen::Vector3d(0.2, 0.0, 0.45);
      s.has_mag = true;
      f(seconds(t), s);
      s.accel += Eigen::Vector3d(accel_noise(rng), accel_noise(rng), accel_noise(rng));
      s.gyro += Eigen::Vector3d(gyro_noise(rng), gyro_noise(rng), gyro_noise(rng));
      samples.push_back(s);
      t += from_seconds(1.0 / rate_hz);
    }
  }
  void rest(double duration) {
    add(duration, [](double, ImuSample&) {});
  }
};

/// Fastening (Fig. 5-5 a): broadband vibration of high magnitude on top of gravity.
inline std::function<void(double, ImuSample&)> fastening(double amplitude, std::uint64_t seed) {
  auto rng = std::make_shared<std::mt19937_64>(seed);
  return [rng, amplitude](double time, ImuSample& s) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    // Mostly along the tool axis (the socket hammers the bolt head), some sideways.
    s.accel += amplitude * Eigen::Vector3d(0.2 * std::sin(2 * kPi * 43 * time) + 0.1 * u(*rng),
                                           0.2 * std::cos(2 * kPi * 41 * time) + 0.1 * u(*rng),
                                           std::sin(2 * kPi * 37 * time) + 0.2 * u(*rng));
    s.gyro += Eigen::Vector3d(0.05 * u(*rng), 0.05 * u(*rng), 0.1 * u(*rng));
    // The motor's current shows in the field (§4.4.3).
    s.mag += Eigen::Vector3d(0.15 * std::sin(2 * kPi * kMotorHz * time), 0.0, 0.0);
  };
}

/// Free-running in the air (Fig. 5-5 b): high frequency, low magnitude.
inline void free_run(double time, ImuSample& s) {
  s.accel += 3.0 * Eigen::Vector3d(std::sin(2 * kPi * 37 * time), std::cos(2 * kPi * 43 * time), 0);
  s.mag += Eigen::Vector3d(0.15 * std::sin(2 * kPi * kMotorHz * time), 0.0, 0.0);
}

/// Hand shaking (Fig. 5-5 c): low frequency, high magnitude.
inline void hand_shake(double time, ImuSample& s) {
  s.accel +=
      Eigen::Vector3d(4.0 * std::cos(2 * kPi * 3 * time), 0, 16.0 * std::sin(2 * kPi * 3 * time));
  s.gyro += Eigen::Vector3d(0.8 * std::cos(2 * kPi * 3 * time), 0.0, 0.0);
}

/// Normal movement (Fig. 5-5 d): low frequency, low magnitude.
inline void normal_motion(double time, ImuSample& s) {
  s.accel +=
      Eigen::Vector3d(2.0 * std::sin(2 * kPi * 0.8 * time), 1.5 * std::cos(2 * kPi * 0.6 * time),
                      1.0 * std::sin(2 * kPi * 1.1 * time));
  s.gyro += Eigen::Vector3d(0.3 * std::sin(2 * kPi * 0.5 * time), 0.2,
                            -0.4 * std::cos(2 * kPi * 0.7 * time));
}

/// Spinning on the balancer wire: the tool turns about the vertical, its position still.
inline void spin_on_wire(double, ImuSample& s) {
  s.gyro += Eigen::Vector3d(0.0, 0.0, 0.6);
}

} // namespace fastrack::fusion::test
