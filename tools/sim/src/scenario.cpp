#include <fastrack/sim/scenario.hpp>

#include <toml++/toml.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <set>
#include <sstream>

namespace fastrack::sim {

namespace {

using config::ConfigError;

int line_of(const toml::node& node) {
  return static_cast<int>(node.source().begin.line);
}

/// Reads one table; every key read is remembered so finish() can reject the rest.
class TableReader {
public:
  TableReader(const toml::table& table, std::string path, const std::string& file)
      : table_(table)
      , path_(std::move(path))
      , file_(file) {}

  std::string key_name(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }

  const toml::node* node(std::string_view key) {
    seen_.insert(std::string(key));
    return table_.get(key);
  }

  [[noreturn]] void fail(std::string_view key, const std::string& message) const {
    const toml::node* n = table_.get(key);
    throw ConfigError(file_, n ? line_of(*n) : line_of(table_), key_name(key), message);
  }

  void get(std::string_view key, double& out) {
    if (const toml::node* n = node(key)) {
      if (const auto v = n->value<double>()) { // integers convert too
        if (!std::isfinite(*v)) {
          fail(key, "must be a finite number");
        }
        out = *v;
      } else {
        fail(key, "expected a number");
      }
    }
  }
  void get_nonnegative(std::string_view key, double& out) {
    get(key, out);
    if (out < 0.0) {
      fail(key, "must not be negative");
    }
  }
  void get_positive(std::string_view key, double& out) {
    get(key, out);
    if (!(out > 0.0)) {
      fail(key, "must be positive");
    }
  }
  void get_count(std::string_view key, int& out, int min, int max) {
    if (const toml::node* n = node(key)) {
      const auto v = n->value_exact<std::int64_t>();
      if (!v) {
        fail(key, "expected an integer");
      }
      if (*v < min || *v > max) {
        fail(key, "must be " + std::to_string(min) + ".." + std::to_string(max));
      }
      out = static_cast<int>(*v);
    }
  }
  void get_probability(std::string_view key, double& out) {
    get(key, out);
    if (out < 0.0 || out > 1.0) {
      fail(key, "a probability: 0..1");
    }
  }
  void get(std::string_view key, std::string& out) {
    if (const toml::node* n = node(key)) {
      if (const auto v = n->value<std::string>()) {
        out = *v;
      } else {
        fail(key, "expected a string");
      }
    }
  }
  template <std::size_t N>
  void get(std::string_view key, std::array<double, N>& out) {
    if (const toml::node* n = node(key)) {
      const toml::array* arr = n->as_array();
      if (!arr || arr->size() != N) {
        fail(key, "expected an array of " + std::to_string(N) + " numbers");
      }
      for (std::size_t i = 0; i < N; ++i) {
        const auto v = arr->get(i)->value<double>();
        if (!v || !std::isfinite(*v)) {
          fail(key, "expected an array of " + std::to_string(N) + " numbers");
        }
        out[i] = *v;
      }
    }
  }

  void finish() const {
    for (const auto& [k, v] : table_) {
      if (!seen_.contains(std::string(k.str()))) {
        throw ConfigError(file_, line_of(v), key_name(k.str()), "unknown key");
      }
    }
  }

private:
  const toml::table& table_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> seen_;
};

StepAction parse_action(TableReader& r, std::string_view key, const std::string& text) {
  static const std::pair<const char*, StepAction> names[] = {
      {"fasten", StepAction::Fasten}, {"attempt", StepAction::Attempt},
      {"idle", StepAction::Idle},     {"freerun", StepAction::FreeRun},
      {"shake", StepAction::Shake},   {"spin", StepAction::Spin},
      {"home", StepAction::Home},     {"pivot", StepAction::Pivot}};
  for (const auto& [name, action] : names) {
    if (text == name) {
      return action;
    }
  }
  r.fail(key, "unknown action \"" + text +
                  "\" (fasten, attempt, idle, freerun, shake, spin, home, pivot)");
}

ScenarioStep parse_step(const toml::table& table, int index, const std::string& file) {
  TableReader r(table, "step[" + std::to_string(index) + "]", file);
  ScenarioStep step;
  step.line = line_of(table);
  std::string action;
  if (!r.node("action")) {
    throw ConfigError(file, step.line, r.key_name("action"), "missing (every step needs one)");
  }
  r.get("action", action);
  step.action = parse_action(r, "action", action);
  r.get("bolt", step.bolt);
  const bool needs_bolt = step.action == StepAction::Fasten || step.action == StepAction::Attempt ||
                          step.action == StepAction::Pivot;
  if (needs_bolt && step.bolt.empty()) {
    throw ConfigError(file, step.line, r.key_name("bolt"), "missing (" + action + " needs a bolt)");
  }
  if (!step.bolt.empty() && !needs_bolt && step.action != StepAction::FreeRun) {
    r.fail("bolt", "only fasten, attempt, pivot and freerun steps take a bolt");
  }
  std::string result = "ok";
  if (r.node("result")) {
    if (step.action != StepAction::Fasten) {
      r.fail("result", "only fasten steps have a result");
    }
    r.get("result", result);
    if (result != "ok" && result != "nok") {
      r.fail("result", "expected \"ok\" or \"nok\"");
    }
  }
  step.result_ok = result == "ok";
  if (r.node("duration")) {
    double d = 0.0;
    r.get_positive("duration", d);
    step.duration = d;
  }
  if (r.node("vibration")) {
    if (step.action != StepAction::Attempt) {
      r.fail("vibration", "only attempt steps take this (a fasten step's tool vibrates anyway)");
    }
    const toml::node* v = r.node("vibration");
    if (!v->value<bool>()) {
      r.fail("vibration", "expected true or false");
    }
    step.vibration = *v->value<bool>();
  }
  if (r.node("turns")) {
    if (step.action != StepAction::Spin) {
      r.fail("turns", "only spin steps take turns");
    }
    r.get_positive("turns", step.turns);
  }
  if (r.node("tilt")) {
    if (step.action != StepAction::Pivot) {
      r.fail("tilt", "only pivot steps take a tilt");
    }
    r.get_positive("tilt", step.tilt_deg);
    if (step.tilt_deg > 45.0) {
      r.fail("tilt", "above 45° the socket leaves the cup");
    }
  }
  if (r.node("amplitude") || r.node("frequency")) {
    if (step.action != StepAction::Shake) {
      r.fail(r.node("amplitude") ? "amplitude" : "frequency", "only shake steps take this");
    }
    r.get_positive("amplitude", step.amplitude_m);
    r.get_positive("frequency", step.frequency_hz);
    if (step.amplitude_m > 0.1) {
      r.fail("amplitude", "a hand shake above 0.1 m is not a shake");
    }
  }
  r.finish();
  return step;
}

} // namespace

const char* motor_profile_name(MotorProfile profile) {
  switch (profile) {
  case MotorProfile::Thesis:
    return "thesis";
  case MotorProfile::Electric:
    return "electric";
  case MotorProfile::Pneumatic:
    return "pneumatic";
  case MotorProfile::Pulse:
    return "pulse";
  }
  return "?";
}

const char* action_name(StepAction action) {
  switch (action) {
  case StepAction::Fasten:
    return "fasten";
  case StepAction::Attempt:
    return "attempt";
  case StepAction::Idle:
    return "idle";
  case StepAction::FreeRun:
    return "freerun";
  case StepAction::Shake:
    return "shake";
  case StepAction::Spin:
    return "spin";
  case StepAction::Home:
    return "home";
  case StepAction::Pivot:
    return "pivot";
  }
  return "?";
}

void Scenario::make_ideal() {
  imu = ImuErrors{};
  imu.gyro_bias_dps = 0.0;
  imu.gyro_bias_walk_dps = 0.0;
  imu.gyro_noise_dps = 0.0;
  imu.gyro_scale_ppm = 0.0;
  imu.gyro_saturation_dps = 0.0; // 0 = no clipping
  imu.gyro_lsb_dps = 0.0;
  imu.accel_bias_mg = 0.0;
  imu.accel_scale_ppm = 0.0;
  imu.accel_misalignment_deg = 0.0;
  imu.accel_noise_mg = 0.0;
  imu.accel_lsb_mg = 0.0;
  imu.accel_saturation_g = 0.0;
  imu.mag_noise_gauss = 0.0;
  encoder.slow_error_m = 0.0;
  encoder.dropout_probability = 0.0;
  timing.imu_jitter_ms = 0.0;
  timing.can_jitter_ms = 0.0;
  timing.imu_clock_ppm = 0.0;
}

Scenario parse_scenario(std::string_view text, const std::string& name,
                        const std::filesystem::path& folder) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw ConfigError(name, static_cast<int>(e.source().begin.line), "",
                      std::string(e.description()));
  }
  Scenario sc;
  sc.source = name;
  TableReader top(root, "", name);

  std::string station;
  top.get("station", station);
  if (!station.empty()) {
    const std::filesystem::path p(station);
    sc.station = p.is_absolute() ? p : (folder / p).lexically_normal();
  }
  top.get("name", sc.name);
  // 100000 cycles of the shortest scenario are days of session: enough for any soak.
  top.get_count("cycles", sc.cycles, 1, 100000);

  auto section = [&](std::string_view key) -> const toml::table* {
    const toml::node* n = top.node(key);
    if (!n) {
      return nullptr;
    }
    if (!n->as_table()) {
      top.fail(key, "expected a table");
    }
    return n->as_table();
  };

  if (const toml::table* t = section("tracker")) {
    TableReader r(*t, "tracker", name);
    r.get("init", sc.tracker_init);
    if (sc.tracker_init != "known" && sc.tracker_init != "unknown") {
      r.fail("init", "expected \"known\" or \"unknown\"");
    }
    r.finish();
  }
  if (const toml::table* t = section("imu_errors")) {
    TableReader r(*t, "imu_errors", name);
    ImuErrors& e = sc.imu;
    r.get_nonnegative("gyro_bias_dps", e.gyro_bias_dps);
    r.get_nonnegative("gyro_bias_walk_dps", e.gyro_bias_walk_dps);
    r.get_nonnegative("gyro_noise_dps", e.gyro_noise_dps);
    r.get_nonnegative("gyro_scale_ppm", e.gyro_scale_ppm);
    r.get_nonnegative("gyro_saturation_dps", e.gyro_saturation_dps);
    r.get_nonnegative("gyro_lsb_dps", e.gyro_lsb_dps);
    r.get_nonnegative("accel_bias_mg", e.accel_bias_mg);
    r.get_nonnegative("accel_scale_ppm", e.accel_scale_ppm);
    r.get_nonnegative("accel_misalignment_deg", e.accel_misalignment_deg);
    r.get_nonnegative("accel_noise_mg", e.accel_noise_mg);
    r.get_nonnegative("accel_lsb_mg", e.accel_lsb_mg);
    r.get_nonnegative("accel_saturation_g", e.accel_saturation_g);
    r.get_nonnegative("mag_noise_gauss", e.mag_noise_gauss);
    r.finish();
  }
  if (const toml::table* t = section("encoder_errors")) {
    TableReader r(*t, "encoder_errors", name);
    r.get_nonnegative("slow_error_m", sc.encoder.slow_error_m);
    r.get("slow_error_rad_s", sc.encoder.slow_error_rad_s);
    r.get_nonnegative("dropout_probability", sc.encoder.dropout_probability);
    if (sc.encoder.dropout_probability > 0.5) {
      r.fail("dropout_probability", "above 0.5 the balancer is broken, not noisy");
    }
    r.finish();
  }
  if (const toml::table* t = section("timing")) {
    TableReader r(*t, "timing", name);
    r.get_nonnegative("imu_jitter_ms", sc.timing.imu_jitter_ms);
    r.get_nonnegative("can_jitter_ms", sc.timing.can_jitter_ms);
    r.get("imu_clock_ppm", sc.timing.imu_clock_ppm);
    r.get_positive("timer_wrap_s", sc.timing.timer_wrap_s);
    if (sc.timing.imu_jitter_ms > 5.0) {
      r.fail("imu_jitter_ms", "at most 5 ms (packets would arrive out of order)");
    }
    if (sc.timing.can_jitter_ms > 1.0) {
      r.fail("can_jitter_ms", "at most 1 ms");
    }
    if (std::abs(sc.timing.imu_clock_ppm) > 1000.0) {
      r.fail("imu_clock_ppm", "at most ±1000 ppm");
    }
    if (sc.timing.timer_wrap_s > 218.0) {
      r.fail("timer_wrap_s", "the timer wraps every 218.45 s");
    }
    r.finish();
  }
  if (const toml::table* t = section("operator")) {
    TableReader r(*t, "operator", name);
    OperatorSettings& o = sc.op;
    r.get("standpoint", o.standpoint);
    r.get_nonnegative("yaw_spread_deg", o.yaw_spread_deg);
    r.get_positive("lift_m", o.lift_m);
    r.get_positive("hover_m", o.hover_m);
    r.get_positive("speed", o.speed);
    r.get("start", o.start);
    if (o.start != "holder" && o.start != "air") {
      r.fail("start", "expected \"holder\" or \"air\"");
    }
    r.get_positive("holder_start_s", o.holder_start_s);
    r.get_positive("holder_end_s", o.holder_end_s);
    r.get_positive("settle_s", o.settle_s);
    r.get("rundown_s", o.rundown_s);
    r.get_positive("blocked_wait_s", o.blocked_wait_s);
    if (!(o.rundown_s[0] > 0.0) || o.rundown_s[1] < o.rundown_s[0]) {
      r.fail("rundown_s", "expected [min, max] with 0 < min <= max");
    }
    if (o.speed > 3.0) {
      r.fail("speed", "at most 3 (faster moves saturate every gyro)");
    }
    r.finish();
  }
  if (const toml::table* t = section("motor")) {
    TableReader r(*t, "motor", name);
    MotorSignature& m = sc.motor;
    std::string profile = motor_profile_name(m.profile);
    r.get("profile", profile);
    bool known = false;
    for (MotorProfile p : {MotorProfile::Thesis, MotorProfile::Electric, MotorProfile::Pneumatic,
                           MotorProfile::Pulse}) {
      if (profile == motor_profile_name(p)) {
        m.profile = p;
        known = true;
      }
    }
    if (!known) {
      r.fail("profile", "expected \"thesis\", \"electric\", \"pneumatic\" or \"pulse\"");
    }
    r.get_nonnegative("rundown_rms", m.rundown_rms);
    r.get("tones_hz", m.tones_hz);
    if (!(m.tones_hz[0] > 0.0) || !(m.tones_hz[1] > 0.0)) {
      r.fail("tones_hz", "both tones must be positive (Hz)");
    }
    r.get_probability("broadband_fraction", m.broadband_fraction);
    r.get_probability("peak_probability", m.peak_probability);
    r.get_nonnegative("peak_factor", m.peak_factor);
    r.get_positive("pulse_hz", m.pulse_hz);
    if (m.pulse_hz > 100.0) {
      r.fail("pulse_hz", "at most 100 (impulses per second)");
    }
    r.get_positive("pulse_ring_s", m.pulse_ring_s);
    r.get_nonnegative("pause_rate_hz", m.pause_rate_hz);
    r.get_nonnegative("pause_max_s", m.pause_max_s);
    if (m.pause_max_s > 1.0) {
      r.fail("pause_max_s", "at most 1 s (a longer stop ends the rundown)");
    }
    r.get_nonnegative("rundown_accel", m.rundown_accel);
    r.get_nonnegative("freerun_accel", m.freerun_accel);
    r.get_nonnegative("rundown_gyro", m.rundown_gyro);
    r.get_nonnegative("freerun_gyro", m.freerun_gyro);
    r.get_nonnegative("rundown_mag", m.rundown_mag);
    r.get_nonnegative("freerun_mag", m.freerun_mag);
    r.get("earth_field", m.earth_field);
    r.finish();
  }

  if (const toml::table* t = section("operator_errors")) {
    TableReader r(*t, "operator_errors", name);
    OperatorErrorRates e;
    e.line = line_of(*t);
    r.get_probability("retry_done", e.retry_done);
    r.get_probability("skip_ahead", e.skip_ahead);
    r.get_probability("outside_sequence", e.outside_sequence);
    r.get_probability("nok", e.nok);
    r.get_probability("shake", e.shake);
    r.get_probability("freerun", e.freerun);
    r.finish();
    sc.operator_errors = e;
  }

  const toml::node* steps = top.node("step");
  if (sc.operator_errors) {
    if (steps) {
      top.fail("step", "[operator_errors] draws the steps: leave out [[step]]");
    }
    top.finish();
    return sc;
  }
  if (!steps) {
    throw ConfigError(name, 0, "step",
                      "missing: a scenario needs at least one [[step]] (or [operator_errors])");
  }
  const toml::array* arr = steps->as_array();
  if (!arr || !arr->is_array_of_tables()) {
    top.fail("step", "expected [[step]] tables");
  }
  int index = 0;
  for (const toml::node& n : *arr) {
    sc.steps.push_back(parse_step(*n.as_table(), index++, name));
  }
  top.finish();
  return sc;
}

Scenario load_scenario(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw ConfigError(file.string(), 0, "", "cannot open the scenario file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scenario(text.str(), file.string(), file.parent_path());
}

} // namespace fastrack::sim
