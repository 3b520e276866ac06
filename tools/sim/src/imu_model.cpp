#include <fastrack/protocol/gx2_packet.hpp>
#include <fastrack/sim/imu_model.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fastrack::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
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
  drawn_.gyro_bias = normal3(errors_.gyro_bias_dps * kDeg);
  drawn_.gyro_scale = normal3(errors_.gyro_scale_ppm * 1e-6);
  drawn_.accel_bias = normal3(errors_.accel_bias_mg * 1e-3 * kG);
  drawn_.accel_scale = normal3(errors_.accel_scale_ppm * 1e-6);
  // Small non-orthogonality: off-diagonal terms of 1-sigma misalignment_deg.
  const double m = errors_.accel_misalignment_deg * kDeg;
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

void ImuSensorModel::add_motor(const InertialTruth& truth, const MotorPhase& motor, ImuReading& r) {
  if (motor.activity == MotorActivity::Off) {
    return;
  }
  const double env = envelope(motor);
  const bool rundown = motor.activity == MotorActivity::Rundown;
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
  bias_walk_ += normal3(errors_.gyro_bias_walk_dps * kDeg * std::sqrt(period_));
  Eigen::Vector3d g = r.gyro.cwiseProduct(Eigen::Vector3d::Ones() + drawn_.gyro_scale) +
                      drawn_.gyro_bias + bias_walk_ + normal3(errors_.gyro_noise_dps * kDeg);
  // Accelerometer: misalignment, scale, bias, noise, saturation, quantisation.
  Eigen::Vector3d a = (drawn_.accel_misalignment * r.accel)
                          .cwiseProduct(Eigen::Vector3d::Ones() + drawn_.accel_scale) +
                      drawn_.accel_bias + normal3(errors_.accel_noise_mg * 1e-3 * kG);
  for (int i = 0; i < 3; ++i) {
    // The A/D saturates: a clipped value stays at the limit after quantisation.
    const double g_limit = errors_.gyro_saturation_dps * kDeg;
    g[i] = clip(quantise(clip(g[i], g_limit), errors_.gyro_lsb_dps * kDeg), g_limit);
    const double a_limit = errors_.accel_saturation_g;
    a[i] = kG * clip(quantise(clip(a[i] / kG, a_limit), errors_.accel_lsb_mg * 1e-3), a_limit);
  }
  r.gyro = g;
  r.accel = a;
  r.mag += normal3(errors_.mag_noise_gauss);
  return r;
}

} // namespace fastrack::sim
