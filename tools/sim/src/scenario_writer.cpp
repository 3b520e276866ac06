// format_scenario(): the session folder's scenario.toml says exactly what the
// operator did, so a replay can read each attempt's result from it.
#include <fastrack/config/toml_text.hpp>
#include <fastrack/sim/scenario.hpp>

#include <charconv>
#include <sstream>

namespace fastrack::sim {

namespace {

/// Shortest text that reads back to the same double (std::to_chars).
std::string number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

template <std::size_t N>
std::string numbers(const std::array<double, N>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < N; ++i) {
    out += (i ? ", " : "") + number(v[i]);
  }
  return out + "]";
}

class Writer {
public:
  void table(const char* name) { out_ << "\n[" << name << "]\n"; }
  void key(const char* k, double v) { out_ << k << " = " << number(v) << "\n"; }
  void key(const char* k, const std::string& v) {
    out_ << k << " = " << config::toml_string(v) << "\n";
  }
  template <std::size_t N>
  void key(const char* k, const std::array<double, N>& v) {
    out_ << k << " = " << numbers(v) << "\n";
  }
  std::ostringstream& raw() { return out_; }
  std::string text() const { return out_.str(); }

private:
  std::ostringstream out_;
};

} // namespace

std::string format_scenario(const Scenario& sc) {
  Writer w;
  if (!sc.station.empty()) {
    w.key("station", sc.station.string());
  }
  if (!sc.name.empty()) {
    w.key("name", sc.name);
  }
  if (sc.cycles != 1) {
    w.raw() << "cycles = " << sc.cycles << "\n";
  }
  w.table("tracker");
  w.key("init", sc.tracker_init);

  const OperatorSettings& o = sc.op;
  w.table("operator");
  w.key("standpoint", o.standpoint);
  w.key("yaw_spread_deg", o.yaw_spread_deg);
  w.key("lift_m", o.lift_m);
  w.key("hover_m", o.hover_m);
  w.key("speed", o.speed);
  w.key("start", o.start);
  w.key("holder_start_s", o.holder_start_s);
  w.key("holder_end_s", o.holder_end_s);
  w.key("settle_s", o.settle_s);
  w.key("rundown_s", o.rundown_s);
  w.key("blocked_wait_s", o.blocked_wait_s);

  const ImuErrors& e = sc.imu;
  w.table("imu_errors");
  w.key("gyro_bias_dps", e.gyro_bias_dps);
  w.key("gyro_bias_walk_dps", e.gyro_bias_walk_dps);
  w.key("gyro_noise_dps", e.gyro_noise_dps);
  w.key("gyro_scale_ppm", e.gyro_scale_ppm);
  w.key("gyro_saturation_dps", e.gyro_saturation_dps);
  w.key("gyro_lsb_dps", e.gyro_lsb_dps);
  w.key("accel_bias_mg", e.accel_bias_mg);
  w.key("accel_scale_ppm", e.accel_scale_ppm);
  w.key("accel_misalignment_deg", e.accel_misalignment_deg);
  w.key("accel_noise_mg", e.accel_noise_mg);
  w.key("accel_lsb_mg", e.accel_lsb_mg);
  w.key("accel_saturation_g", e.accel_saturation_g);
  w.key("mag_noise_gauss", e.mag_noise_gauss);

  w.table("encoder_errors");
  w.key("slow_error_m", sc.encoder.slow_error_m);
  w.key("slow_error_rad_s", sc.encoder.slow_error_rad_s);
  w.key("dropout_probability", sc.encoder.dropout_probability);

  w.table("timing");
  w.key("imu_jitter_ms", sc.timing.imu_jitter_ms);
  w.key("can_jitter_ms", sc.timing.can_jitter_ms);
  w.key("imu_clock_ppm", sc.timing.imu_clock_ppm);
  w.key("timer_wrap_s", sc.timing.timer_wrap_s);

  const MotorSignature& m = sc.motor;
  w.table("motor");
  w.key("profile", std::string(motor_profile_name(m.profile)));
  w.key("rundown_rms", m.rundown_rms);
  w.key("tones_hz", m.tones_hz);
  w.key("broadband_fraction", m.broadband_fraction);
  w.key("peak_probability", m.peak_probability);
  w.key("peak_factor", m.peak_factor);
  w.key("pulse_hz", m.pulse_hz);
  w.key("pulse_ring_s", m.pulse_ring_s);
  w.key("pause_rate_hz", m.pause_rate_hz);
  w.key("pause_max_s", m.pause_max_s);
  w.key("rundown_accel", m.rundown_accel);
  w.key("freerun_accel", m.freerun_accel);
  w.key("rundown_gyro", m.rundown_gyro);
  w.key("freerun_gyro", m.freerun_gyro);
  w.key("rundown_mag", m.rundown_mag);
  w.key("freerun_mag", m.freerun_mag);
  w.key("earth_field", m.earth_field);

  if (sc.operator_errors) {
    const OperatorErrorRates& r = *sc.operator_errors;
    w.table("operator_errors");
    w.key("retry_done", r.retry_done);
    w.key("skip_ahead", r.skip_ahead);
    w.key("outside_sequence", r.outside_sequence);
    w.key("nok", r.nok);
    w.key("shake", r.shake);
    w.key("freerun", r.freerun);
  }

  for (const ScenarioStep& s : sc.steps) {
    w.raw() << "\n[[step]]\n";
    w.key("action", std::string(action_name(s.action)));
    if (!s.bolt.empty()) {
      w.key("bolt", s.bolt);
    }
    if (s.action == StepAction::Fasten) {
      w.key("result", std::string(s.result_ok ? "ok" : "nok"));
    }
    if (s.duration) {
      w.key("duration", *s.duration);
    }
    if (s.vibration) {
      w.raw() << "vibration = true\n";
    }
    if (s.action == StepAction::Spin) {
      w.key("turns", s.turns);
    }
    if (s.action == StepAction::Pivot) {
      w.key("tilt", s.tilt_deg);
    }
    if (s.action == StepAction::Shake) {
      w.key("amplitude", s.amplitude_m);
      w.key("frequency", s.frequency_hz);
    }
  }
  return w.text();
}

} // namespace fastrack::sim
