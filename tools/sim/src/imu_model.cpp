#include <fastrack/core/units.hpp>
#include <fastrack/protocol/gx2_packet.hpp>
#include <fastrack/sim/imu_model.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace fastrack::sim {

namespace {

constexpr double kG = gx2::kMetresPerSecond2PerG; // the device's unit
constexpr double kMotorRamp = 0.1;                // s, motor spin-up / spin-down

double quantise(double x, double lsb) {
  return lsb > 0.0 ? std::round(x / lsb) * lsb : x;
}
double clip(double x, double limit) {
  return limit > 0.0 ? std::clamp(x, -limit, limit) : x;
}

/// Smooth fade 0 -> 1 over kMotorRamp at both ends of a motor period.
double envelope(const MotorPhase& m) {
  const double u = std::clamp(std::min(m.since_start, m.until_end) / kMotorRamp, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

} // namespace

ImuSensorModel::ImuSensorModel(const ImuErrors& errors, const MotorSignature& motor,
                               double sample_period, const Eigen::Vector3d& spindle_imu,
                               std::mt19937_64 rng)
    : errors_(errors)
    , motor_(motor)
    , period_(sample_period)
    , spindle_(spindle_imu.normalized())
    , rng_(std::move(rng)) {
  drawn_.gyro_bias = normal3(errors_.gyro_bias_dps * kRadPerDeg);
  drawn_.gyro_scale = normal3(errors_.gyro_scale_ppm * 1e-6);
  drawn_.accel_bias = normal3(errors_.accel_bias_mg * 1e-3 * kG);
  drawn_.accel_scale = normal3(errors_.accel_scale_ppm * 1e-6);
  // Small non-orthogonality: off-diagonal terms of 1-sigma misalignment_deg.
  const double m = errors_.accel_misalignment_deg * kRadPerDeg;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i != j) {
        drawn_.accel_misalignment(i, j) = normal(m);
      }
    }
  }
}

double ImuSensorModel::normal(double sigma) {
  if (sigma <= 0.0) {
    return 0.0;
  }
  return std::normal_distribution<double>(0.0, sigma)(rng_);
}

double ImuSensorModel::uniform(double a, double b) {
  return std::uniform_real_distribution<double>(a, b)(rng_);
}

Eigen::Vector3d ImuSensorModel::normal3(double sigma) {
  const double x = normal(sigma);
  const double y = normal(sigma);
  const double z = normal(sigma);
  return {x, y, z};
}

Eigen::Vector3d ImuSensorModel::radial(double angle) const {
  Eigen::Vector3d e1 = spindle_.unitOrthogonal();
  const Eigen::Vector3d e2 = spindle_.cross(e1);
  return std::cos(angle) * e1 + std::sin(angle) * e2;
}

Eigen::Vector3d ImuSensorModel::profile_vibration(const MotorPhase& motor, double rms) {
  const double t = motor.since_start;
  const bool fresh = motor.activity != last_activity_ || t < last_since_start_;
  last_activity_ = motor.activity;
  last_since_start_ = t;
  if (fresh) {
    // A new motor period: the tones start at random phases, the pulses at random.
    tone_phase_ = {uniform(0.0, 2.0 * std::numbers::pi), uniform(0.0, 2.0 * std::numbers::pi)};
    next_pulse_s_ = uniform(0.0, 1.0 / motor_.pulse_hz);
    ring_.setZero();
    pause_until_s_ = -1.0;
  }
  // Pauses (stick-slip, the pulse unit's cycle): not in the first 0.15 s, nor the last 0.1 s.
  const double total = motor.since_start + motor.until_end;
  // A pause is followed by at least 0.2 s of running (the slip after the stick): two
  // pauses never make one longer than pause_max_s.
  if (motor.activity == MotorActivity::Rundown && t >= pause_until_s_ + 0.2 && t > 0.15 &&
      motor.until_end > 0.1 + motor_.pause_max_s &&
      uniform(0.0, 1.0) < motor_.pause_rate_hz * period_) {
    pause_until_s_ = t + uniform(0.05, std::max(0.05, motor_.pause_max_s));
  }
  if (t < pause_until_s_) {
    ring_.setZero();
    return Eigen::Vector3d::Zero();
  }
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  switch (motor_.profile) {
  case MotorProfile::Electric: {
    // RMS² = A₁² (rotating radial unbalance) + A₂²/2 (axial gear mesh) + 3σ² (broadband),
    // louder as the joint's torque rises (×0.75 at the start to ×1.25 at the end).
    const double progress = total > 0.0 ? std::clamp(t / total, 0.0, 1.0) : 0.0;
    const double load = motor.activity == MotorActivity::Rundown ? 0.75 + 0.5 * progress : 1.0;
    const double r2 = rms * rms * load * load;
    const double tonal = (1.0 - motor_.broadband_fraction) * r2;
    const double a1 = std::sqrt(0.6 * tonal);
    const double a2 = std::sqrt(2.0 * 0.4 * tonal);
    const double sigma = std::sqrt(motor_.broadband_fraction * r2 / 3.0);
    // Evaluated at the sample instants: the tones alias as the 3DM-GX2's samples see them.
    const double w1 = 2.0 * std::numbers::pi * motor_.tones_hz[0] * t + tone_phase_[0];
    const double w2 = 2.0 * std::numbers::pi * motor_.tones_hz[1] * t + tone_phase_[1];
    v = a1 * radial(w1) + a2 * std::sin(w2) * spindle_ + normal3(sigma);
    break;
  }
  case MotorProfile::Pneumatic:
    v = normal3(rms / std::sqrt(3.0));
    if (uniform(0.0, 1.0) < motor_.peak_probability) {
      Eigen::Vector3d d = spindle_ + 0.35 * normal3(1.0);
      v += motor_.peak_factor * rms * (uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0) * d.normalized();
    }
    break;
  case MotorProfile::Pulse: {
    // Impulse P, ringing down by r per sample: RMS² = P²/((1 − r²)·n), n samples apart.
    const double r = std::exp(-period_ / motor_.pulse_ring_s);
    const double n = std::max(1.0, 1.0 / (motor_.pulse_hz * period_));
    const double p = rms * std::sqrt((1.0 - r * r) * n);
    ring_ *= -r; // the ringing alternates as the samples see it
    if (t >= next_pulse_s_) {
      // A torsional impulse: tangential at the IMU, about the spindle.
      ring_ = p * (radial(uniform(0.0, 2.0 * std::numbers::pi)) + 0.3 * spindle_).normalized();
      next_pulse_s_ += (1.0 / motor_.pulse_hz) * uniform(0.85, 1.15);
    }
    v = ring_;
    break;
  }
  case MotorProfile::Thesis:
    break;
  }
  return v;
}

void ImuSensorModel::add_motor(const InertialTruth& truth, const MotorPhase& motor, ImuReading& r) {
  if (motor.activity == MotorActivity::Off) {
    last_activity_ = MotorActivity::Off;
    return;
  }
  const double env = envelope(motor);
  const bool rundown = motor.activity == MotorActivity::Rundown;
  if (motor_.profile != MotorProfile::Thesis) {
    const double rms = rundown ? motor_.rundown_rms : motor_.freerun_accel;
    r.accel += env * profile_vibration(motor, rms);
    r.gyro += env * normal3(rundown ? motor_.rundown_gyro : motor_.freerun_gyro);
    const Eigen::Vector3d field_dir = r.mag.norm() > 1e-9 ? r.mag.normalized() : spindle_;
    peak_next_ = !peak_next_;
    const double sign = peak_next_ ? 1.0 : -1.0;
    const Eigen::Vector3d b = (field_dir + 0.3 * spindle_).normalized();
    const double mag = rundown ? motor_.rundown_mag : motor_.freerun_mag;
    r.mag += env * mag * (0.5 + sign * uniform(0.7, 1.3)) * b;
    return;
  }
  // Vibration direction: along the spindle, scattered by up to ~20° per sample.
  Eigen::Vector3d d =
      spindle_ + 0.35 * Eigen::Vector3d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
  d.normalize();
  Eigen::Vector3d field_dir = r.mag.norm() > 1e-9 ? r.mag.normalized() : spindle_;
  if (rundown) {
    // Fastening (Fig. 5-5 a): high frequency and high magnitude. Samples alternate
    // between vibration peaks (|a| above 20 m/s²) and troughs, with an occasional
    // missed peak: about four peaks per 0.1 s at 100 Hz (Rules 5-4..5-7 need three).
    double amplitude = 0.0;
    if (peak_next_) {
      amplitude = motor_.rundown_accel * uniform(1.0, 1.5);
      // A peak adds to the static specific force (|f + v| >= |v|).
      if (truth.specific_force.dot(d) < 0.0) {
        amplitude = -amplitude;
      }
      peak_next_ = false;
    } else {
      amplitude = motor_.rundown_accel * uniform(-0.12, 0.12);
      peak_next_ = uniform(0.0, 1.0) > 0.2;
    }
    r.accel += env * amplitude * d;
    r.gyro += env * normal3(motor_.rundown_gyro);
    // Motor current field (Fig. 4-3 a): a field that alternates at the sample rate
    // and modulates the magnitude (Rules 4-3..4-10: |Δ|m|| > 0.02 G peaks).
    const double sign = peak_next_ ? 1.0 : -1.0;
    const Eigen::Vector3d b = (field_dir + 0.3 * spindle_).normalized();
    r.mag += env * motor_.rundown_mag * (0.5 + sign * uniform(0.7, 1.3)) * b;
  } else {
    // Free-running in the air (Fig. 5-5 b, Fig. 4-3): high frequency, low magnitude.
    peak_next_ = !peak_next_;
    const double sign = peak_next_ ? 1.0 : -1.0;
    r.accel += env * sign * motor_.freerun_accel * uniform(0.5, 1.5) * d;
    r.gyro += env * normal3(motor_.freerun_gyro);
    const Eigen::Vector3d b = (field_dir + 0.3 * spindle_).normalized();
    r.mag += env * motor_.freerun_mag * (0.5 + sign * uniform(0.7, 1.3)) * b;
  }
}

ImuReading ImuSensorModel::measure(const InertialTruth& truth, const MotorPhase& motor) {
  ImuReading r;
  r.accel = truth.specific_force;
  r.gyro = truth.rate;
  const Eigen::Vector3d earth(motor_.earth_field[0], motor_.earth_field[1], motor_.earth_field[2]);
  r.mag = truth.orientation.conjugate() * earth;
  add_motor(truth, motor, r);

  // Gyro: scale, bias, bias random walk, white noise, saturation, quantisation.
  bias_walk_ += normal3(errors_.gyro_bias_walk_dps * kRadPerDeg * std::sqrt(period_));
  Eigen::Vector3d g = r.gyro.cwiseProduct(Eigen::Vector3d::Ones() + drawn_.gyro_scale) +
                      drawn_.gyro_bias + bias_walk_ + normal3(errors_.gyro_noise_dps * kRadPerDeg);
  // Accelerometer: misalignment, scale, bias, noise, saturation, quantisation.
  Eigen::Vector3d a = (drawn_.accel_misalignment * r.accel)
                          .cwiseProduct(Eigen::Vector3d::Ones() + drawn_.accel_scale) +
                      drawn_.accel_bias + normal3(errors_.accel_noise_mg * 1e-3 * kG);
  for (int i = 0; i < 3; ++i) {
    // The A/D saturates: a clipped value stays at the limit after quantisation.
    const double g_limit = errors_.gyro_saturation_dps * kRadPerDeg;
    g[i] = clip(quantise(clip(g[i], g_limit), errors_.gyro_lsb_dps * kRadPerDeg), g_limit);
    const double a_limit = errors_.accel_saturation_g;
    a[i] = kG * clip(quantise(clip(a[i] / kG, a_limit), errors_.accel_lsb_mg * 1e-3), a_limit);
  }
  r.gyro = g;
  r.accel = a;
  r.mag += normal3(errors_.mag_noise_gauss);
  return r;
}

} // namespace fastrack::sim
