// A scenario file (TOML): what the operator does, in steps, and how imperfect the
// sensors are. The bundled files in tools/scenarios/ document every key at the top.
// Errors are config::ConfigError naming file, line and key.
#pragma once

#include <fastrack/config/station.hpp>

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fastrack::sim {

using config::Vec3;

enum class StepAction { Fasten, Attempt, Idle, FreeRun, Shake, Spin, Home, Pivot };

struct ScenarioStep {
  StepAction action = StepAction::Idle;
  std::string bolt;      ///< fasten, attempt, pivot (the cup sits on it); optional for freerun
  bool result_ok = true; ///< fasten: the tool controller's result
  std::optional<double>
      duration; ///< s: rundown (fasten), wait (attempt), idle, freerun, shake, spin
  /// attempt: the IMU sees a rundown's vibration while the operator waits, though the
  /// tool does not run (a neighbour's pulse tool on the same fixture): the controller
  /// reports it disabled and not running.
  bool vibration = false;
  double turns = 1.0;        ///< spin
  double amplitude_m = 0.03; ///< shake: translation amplitude
  double frequency_hz = 4.0; ///< shake
  double tilt_deg = 15.0;    ///< pivot: the tool tilted this far each way, about two axes
  int line = 0;              ///< where the step starts in the file
};

/// IMU errors; stochastic values are 1-sigma of a per-session (or per-sample) draw.
struct ImuErrors {
  double gyro_bias_dps = 0.2;        ///< constant per axis
  double gyro_bias_walk_dps = 0.002; ///< random walk, °/s per √s
  double gyro_noise_dps = 0.05;      ///< white, per sample
  double gyro_scale_ppm = 3000.0;
  double gyro_saturation_dps = 300.0;
  double gyro_lsb_dps = 0.0092; ///< quantisation step (16 bits over ±300 °/s); 0 = none
  double accel_bias_mg = 5.0;
  double accel_scale_ppm = 3000.0;
  double accel_misalignment_deg = 0.2;
  double accel_noise_mg = 1.5;
  double accel_lsb_mg = 0.15; ///< 16 bits over ±5 g; 0 = none
  double accel_saturation_g = 5.0;
  double mag_noise_gauss = 0.001;
};

/// Balancer errors (thesis §6.4, Fig. 6-15: no noise, a slowly varying error of
/// at most 7 mm, sinusoids of 0.1, 0.15 and 0.3 rad/s per axis).
struct EncoderErrors {
  double slow_error_m = 0.007; ///< bound on the error's norm
  Vec3 slow_error_rad_s{0.1, 0.15, 0.3};
  double dropout_probability = 0.002; ///< per SYNC: TPDO2 missing
};

struct SessionTiming {
  double imu_jitter_ms = 1.0; ///< host arrival jitter, uniform [0, this]
  double can_jitter_ms = 0.2;
  double imu_clock_ppm = 0.0; ///< device clock rate error against the host
  double timer_wrap_s = 40.0; ///< GX2 timer wraps this long into the session
};

struct OperatorSettings {
  Vec3 standpoint{0.0, -1.0, 1.0}; ///< where the operator stands: sets the natural turn about z
  double yaw_spread_deg = 8.0;     ///< 1-sigma of that turn, per visit
  double lift_m = 0.06;            ///< approach / retract height above a bolt
  double hover_m = 0.02;           ///< free-run height above a bolt
  double speed = 1.0;              ///< > 1: faster moves
  std::string start = "holder";    ///< "holder" or "air" (hanging, turned at random about Z)
  double holder_start_s = 3.0;
  double holder_end_s = 2.0;
  double settle_s = 0.4; ///< still at the bolt before pressing the trigger
  std::array<double, 2> rundown_s{1.0, 3.0};
  double blocked_wait_s = 1.5;
};

/// How the motor shakes the IMU during a rundown ([motor] profile).
enum class MotorProfile {
  Thesis,    ///< alternating peaks above 20 m/s² (thesis Fig. 5-5 a): rundown_accel
  Electric,  ///< motor unbalance (radial, rotating) and gear-mesh (axial) tones, aliased
             ///< at the sample rate, over a broadband floor; louder as the torque rises
  Pneumatic, ///< broadband air-motor vibration with occasional peaks
  Pulse,     ///< impulses at pulse_hz, each ringing down over pulse_ring_s
};

const char* motor_profile_name(MotorProfile profile);

/// The motor's sensor-level signature (thesis Fig. 4-3, 5-5).
struct MotorSignature {
  MotorProfile profile = MotorProfile::Thesis;
  /// electric, pneumatic, pulse: the rundown vibration's RMS at the IMU (vector), m/s²
  double rundown_rms = 7.0;
  /// electric: motor (unbalance, radial) and gear-mesh (axial) tones, Hz
  std::array<double, 2> tones_hz{183.0, 61.0};
  double broadband_fraction = 0.3; ///< electric: share of the RMS that is broadband
  double peak_probability = 0.05;  ///< pneumatic: per sample, a peak of peak_factor × RMS
  double peak_factor = 3.0;        ///< pneumatic
  double pulse_hz = 18.0;          ///< pulse: impulses per second
  double pulse_ring_s = 0.012;     ///< pulse: each impulse's ring-down time constant, s
  /// electric, pneumatic, pulse: pauses inside a rundown (stick-slip, the pulse unit's
  /// oil cycle), per second of rundown, each up to pause_max_s long
  double pause_rate_hz = 0.0;
  double pause_max_s = 0.3;
  double rundown_accel = 22.0; ///< m/s², vibration amplitude at the IMU
  double freerun_accel = 2.0;  ///< m/s², free-run vibration amplitude (every profile)
  double rundown_gyro = 0.03;  ///< rad/s
  double freerun_gyro = 0.01;
  double rundown_mag = 0.05; ///< G, alternating motor-current field
  double freerun_mag = 0.03;
  Vec3 earth_field{0.18, 0.0, -0.48}; ///< G, fixed frame
};

/// [operator_errors]: instead of fixed [[step]]s, each cycle's steps are drawn
/// from these rates with the seed. Probabilities are per due bolt: before the
/// operator fastens it, each error happens (or not) once, in a random order.
struct OperatorErrorRates {
  double retry_done = 0.0;       ///< a second try at a bolt already OK in this cycle
  double skip_ahead = 0.0;       ///< a try at a later bolt of the sequence
  double outside_sequence = 0.0; ///< a try at a bolt the sequence never names
  double nok = 0.0;              ///< the rundown ends NOK and is retried (at most nok_retries)
  double shake = 0.0;            ///< hand shaking (amplitude and frequency drawn)
  double freerun = 0.0;          ///< the motor run in the air, above some bolt
  int line = 0;                  ///< where the table starts in the file
};

struct Scenario {
  std::filesystem::path source;
  std::string name;
  std::filesystem::path station;      ///< resolved against the scenario's folder
  std::string tracker_init = "known"; ///< [tracker] init: "known" or "unknown" (for the tracker)
  /// The steps of one cycle: from the tool taken out of its holder to its return.
  /// Empty when operator_errors generates them.
  std::vector<ScenarioStep> steps;
  std::optional<OperatorErrorRates> operator_errors;
  /// `cycles = N`: the steps N times, the tool resting in its holder in between
  /// (holder_end_s, then holder_start_s), attempts numbered on through the session.
  int cycles = 1;
  ImuErrors imu;
  EncoderErrors encoder;
  SessionTiming timing;
  OperatorSettings op;
  MotorSignature motor;

  /// Every sensor error off (--ideal): no bias, noise, scale, misalignment,
  /// quantisation, saturation, encoder error, dropout, jitter or clock error.
  void make_ideal();
};

Scenario load_scenario(const std::filesystem::path& file);
Scenario parse_scenario(std::string_view text, const std::string& name,
                        const std::filesystem::path& folder);

const char* action_name(StepAction action);

/// The scenario as a TOML file parse_scenario() reads back to the same values
/// (numbers in their shortest exact form): every setting, then `cycles` and
/// [operator_errors] if set, then the steps.
std::string format_scenario(const Scenario& scenario);

} // namespace fastrack::sim
