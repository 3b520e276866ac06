#include <fastrack/fusion/types.hpp>
#include <fastrack/protocol/balancer.hpp>
#include <fastrack/protocol/gx2_packet.hpp>
#include <fastrack/session/can_log.hpp>
#include <fastrack/session/imu_log.hpp>
#include <fastrack/session/station_geometry.hpp>
#include <fastrack/session/tool_log.hpp>
#include <fastrack/session/truth_csv.hpp>
#include <fastrack/sim/operator_model.hpp>
#include <fastrack/sim/random_streams.hpp>
#include <fastrack/sim/session_simulator.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

namespace fastrack::sim {

namespace {

constexpr TimeNs kEpoch = kSessionEpochSeconds * 1'000'000'000LL;
constexpr TimeNs kImuStart = 20'000'000;  // first IMU sample 20 ms into the session
constexpr TimeNs kNmtAt = 30'000'000;     // the controller starts the nodes
constexpr TimeNs kSyncStart = 50'000'000; // first SYNC
constexpr TimeNs kHeartbeatStart = 105'000'000;
constexpr TimeNs kHeartbeatPeriod = 100'000'000; // wire.md §2: 100 ms
constexpr TimeNs kTpdoSpacing = 250'000;         // ~ one 8-byte frame at 500 kbit/s, with margin
constexpr const char* kCanIface = "can0";

Eigen::Vector3d vec(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) {
    throw std::runtime_error(file.string() + ": cannot write");
  }
}

double to_s(TimeNs since_epoch) {
  return static_cast<double>(since_epoch) * 1e-9;
}

/// Balancer error of thesis §6.4 (Fig. 6-15): a sinusoid per axis at 0.1, 0.15 and
/// 0.3 rad/s; the amplitudes are slow_error_m/√3 so the error's norm stays within
/// slow_error_m (the station's max_error bounds the norm, (5-17)).
class EncoderError {
public:
  EncoderError(const EncoderErrors& e, std::mt19937_64& rng)
      : e_(e) {
    std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
    for (double& p : phase_) {
      p = phase(rng);
    }
  }
  Eigen::Vector3d at(double t) const {
    const double a = e_.slow_error_m / std::sqrt(3.0);
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      out[i] = a * std::sin(e_.slow_error_rad_s[static_cast<std::size_t>(i)] * t +
                            phase_[static_cast<std::size_t>(i)]);
    }
    return out;
  }

private:
  EncoderErrors e_;
  std::array<double, 3> phase_{};
};

struct TimedFrame {
  TimeNs t;
  protocol::CanFrame frame;
};

void write_can_log(const std::filesystem::path& file, const config::Station& station,
                   const Scenario& sc, const Trajectory& trajectory, std::uint64_t seed,
                   SimulationSummary& summary) {
  const protocol::BalancerGeometry geometry = session::balancer_geometry(station);
  std::mt19937_64 rng = make_rng(seed, RandomStream::Balancer);
  const EncoderError error(sc.encoder, rng);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto jitter = [&](double max_ms) {
    return max_ms > 0.0 ? static_cast<TimeNs>(std::llround(unit(rng) * max_ms * 1e6)) : TimeNs{0};
  };
  const std::uint8_t nodes[3] = {geometry.node_length, geometry.node_alpha, geometry.node_beta};

  session::CanLogWriter log(file);
  const auto put = [&](TimeNs t, const protocol::CanFrame& f) {
    log.write(kEpoch + t, kCanIface, f);
    ++summary.can_frames;
  };
  // Boot-up of the three nodes, then the controller's NMT start (wire.md §2).
  for (int i = 0; i < 3; ++i) {
    put(1'000'000 + i * 500'000, protocol::make_heartbeat(nodes[i], protocol::NmtState::BootUp));
  }
  put(kNmtAt, protocol::make_nmt_start(0));

  const TimeNs period = geometry.sync_period;
  const auto end = static_cast<TimeNs>(trajectory.duration() * 1e9);
  TrajectoryCursor cursor(trajectory);
  TimeNs next_heartbeat = kHeartbeatStart;
  std::vector<TimedFrame> frames;
  for (TimeNs sync = kSyncStart; sync <= end; sync += period) {
    frames.clear();
    const TimeNs t_sync = sync + jitter(sc.timing.can_jitter_ms);
    frames.push_back({t_sync, protocol::make_sync()});
    // Every encoder latches its value at the SYNC (transmission type 1).
    const double t = to_s(t_sync);
    const Eigen::Vector3d p = cursor.at(t).p + error.at(t);
    const protocol::BalancerRaw raw = protocol::cardan_inverse(geometry, to_vec3(p));
    const std::uint32_t values[3] = {raw.length_um, raw.alpha_counts, raw.beta_counts};
    // A dropout: one node's TPDO2 (or, less often, all three) never comes.
    int dropped = -1;
    if (unit(rng) < sc.encoder.dropout_probability) {
      dropped = unit(rng) < 0.3 ? 3 : static_cast<int>(unit(rng) * 3.0) % 3;
    }
    for (int i = 0; i < 3; ++i) {
      if (dropped == 3 || dropped == i) {
        ++summary.missing_tpdo;
        continue;
      }
      frames.push_back({t_sync + (i + 1) * kTpdoSpacing + jitter(sc.timing.can_jitter_ms / 4.0),
                        protocol::make_tpdo2(nodes[i], values[i])});
    }
    while (next_heartbeat < sync + period) {
      for (int i = 0; i < 3; ++i) {
        frames.push_back({next_heartbeat + i * 300'000,
                          protocol::make_heartbeat(nodes[i], protocol::NmtState::Operational)});
      }
      next_heartbeat += kHeartbeatPeriod;
    }
    std::stable_sort(frames.begin(), frames.end(),
                     [](const TimedFrame& a, const TimedFrame& b) { return a.t < b.t; });
    for (const TimedFrame& f : frames) {
      put(f.t, f.frame);
    }
    ++summary.syncs;
  }
  log.flush();
}

MotorPhase motor_phase(const TrajectoryPiece& piece, double t) {
  MotorPhase m;
  m.activity = piece.label.motor;
  m.since_start = t - piece.start;
  m.until_end = piece.end() - t;
  return m;
}

void write_imu_and_truth(const SimulationOptions& options, const config::Station& station,
                         const Scenario& sc, const Trajectory& trajectory,
                         SimulationSummary& summary) {
  const bool cb = station.imu.packet != "C2";
  // The device can only sample at x/51200 s (EEPROM 0xFCA2, wire.md §1).
  const auto x =
      static_cast<std::uint32_t>(std::max(1L, std::lround(51200.0 / station.imu.rate_hz)));
  const double period_s = static_cast<double>(x) / 51200.0;
  const std::uint32_t ticks_per_sample = x * (gx2::kTicksPerSecond / 51200U);
  const double duration = trajectory.duration();

  // Start the timer so that it wraps inside the session (wire.md §1: unwrap it).
  summary.timer_wrap_s = std::min(sc.timing.timer_wrap_s, duration / 2.0);
  const auto to_wrap = static_cast<std::uint64_t>(
      std::llround((summary.timer_wrap_s - to_s(kImuStart)) * gx2::kTicksPerSecond));
  summary.timer_start = static_cast<std::uint32_t>((1ULL << 32) - (to_wrap % (1ULL << 32)));

  ImuMount mount;
  const auto& m = station.imu.mounting;
  mount.imu_to_tool = Eigen::Quaterniond(m[0], m[1], m[2], m[3]).normalized();
  mount.lever_arm = vec(station.imu.lever_arm);
  const Eigen::Vector3d tip_offset = vec(station.tool.tip_offset);
  const Eigen::Vector3d spindle_imu = mount.imu_to_tool.conjugate() * Eigen::Vector3d::UnitZ();

  ImuSensorModel sensor(sc.imu, sc.motor, period_s, spindle_imu,
                        make_rng(options.seed, RandomStream::Imu));
  summary.imu_errors = sensor.drawn();
  std::mt19937_64 host = make_rng(options.seed, RandomStream::HostTiming);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  const std::size_t packet_bytes = cb ? 43 : 31;
  const TimeNs wire = gx2::wire_time_ns(packet_bytes, station.imu.baud);
  const double saturation = sc.imu.gyro_saturation_dps * std::numbers::pi / 180.0;

  session::ImuLogWriter imu_log(options.out / "imu.log");
  session::TruthWriter truth(options.out / "truth.csv");
  TrajectoryCursor cursor(trajectory);
  TimeNs last_arrival = 0;
  const double rate_scale = 1.0 + sc.timing.imu_clock_ppm * 1e-6;
  for (std::uint64_t k = 0;; ++k) {
    const TimeNs t_ns =
        kImuStart +
        static_cast<TimeNs>(std::llround(static_cast<double>(k) * period_s * rate_scale * 1e9));
    const double t = to_s(t_ns);
    if (t > duration) {
      break;
    }
    const TrajectoryPiece& piece = cursor.seek(t);
    const ToolMotion motion = piece.motion->at(t - piece.start);
    const InertialTruth ideal = inertial_truth(motion, mount, station.gravity);
    const ImuReading reading = sensor.measure(ideal, motor_phase(piece, t));
    if (saturation > 0.0 && reading.gyro.cwiseAbs().maxCoeff() >= saturation) {
      ++summary.saturated_samples;
    }

    gx2::Gx2Sample sample;
    sample.command = cb ? gx2::AccelRateMag : gx2::AccelRate;
    for (int i = 0; i < 3; ++i) {
      const auto u = static_cast<std::size_t>(i);
      sample.accel_g[u] = static_cast<float>(reading.accel[i] / gx2::kMetresPerSecond2PerG);
      sample.rate_rads[u] = static_cast<float>(reading.gyro[i]);
      sample.mag_gauss[u] = static_cast<float>(reading.mag[i]);
    }
    sample.timer = summary.timer_start + static_cast<std::uint32_t>(k) * ticks_per_sample;

    // Arrival on the host: after the packet's wire time, plus scheduling jitter.
    const double jitter_ms = sc.timing.imu_jitter_ms;
    TimeNs arrival =
        t_ns + wire +
        (jitter_ms > 0.0 ? static_cast<TimeNs>(std::llround(unit(host) * jitter_ms * 1e6))
                         : TimeNs{0});
    arrival = std::max(arrival, last_arrival + 1'000); // the log's µs stay in order
    last_arrival = arrival;
    if (cb) {
      const gx2::CbPacket bytes = gx2::encode_cb(sample);
      imu_log.write(kEpoch + arrival, false, bytes);
    } else {
      const gx2::C2Packet bytes = gx2::encode_c2(sample);
      imu_log.write(kEpoch + arrival, false, bytes);
    }

    session::TruthRow row;
    row.t = kEpoch + t_ns;
    row.position = to_vec3(motion.p);
    row.orientation = to_quat(motion.q);
    row.tip = to_vec3(motion.p + motion.q * tip_offset);
    row.state = piece.label.state;
    row.bolt = piece.label.bolt;
    row.attempt = piece.label.attempt;
    row.expect_enable = piece.label.expect_enable;
    truth.write(row);
    ++summary.imu_samples;
  }
  imu_log.flush();
  truth.flush();
}

void write_attempts(const std::filesystem::path& file, const PlannedSession& plan) {
  std::ostringstream out;
  out << "attempt,cycle,bolt,kind,expect_enable,result,t_start,t_end\n";
  out.setf(std::ios::fixed);
  out.precision(6);
  const double epoch = static_cast<double>(kSessionEpochSeconds);
  for (const PlannedAttempt& a : plan.attempt_list) {
    out << a.attempt << ',' << a.cycle << ',' << a.bolt << ',' << kind_name(a.kind) << ','
        << (a.expect_enable ? 1 : 0) << ',' << (a.expect_enable ? (a.result_ok ? "ok" : "nok") : "")
        << ',' << epoch + a.t_start << ',' << epoch + a.t_end << '\n';
  }
  write_text(file, out.str());
}

/// RUNNING is seen this long after the motor starts, the result this long after it
/// stops (a controller polled at 20 ms, its result block written after the final angle).
constexpr double kRunningLag = 0.02;
constexpr double kResultLag = 0.05;

/// tool.log (wire.md §4): what the tool controller reported. It runs only at due bolts
/// (the interlock enables it there): enabled when the tool arrives, running with the
/// motor, the result after it, disabled with the result. Free-run is not its doing.
void write_tool_log(const std::filesystem::path& file, const config::Station& station,
                    const PlannedSession& plan) {
  session::ToolLogWriter log(file);
  const auto at = [](double s) { return kEpoch + static_cast<TimeNs>(std::llround(s * 1e9)); };
  session::ToolLogRecord link;
  link.t = at(0.1);
  link.event = session::ToolLogEvent::Link;
  link.up = true;
  log.write(link);
  std::size_t next_piece = 0;
  const auto& pieces = plan.trajectory.pieces();
  for (const PlannedAttempt& a : plan.attempt_list) {
    if (!a.expect_enable) {
      continue;
    }
    const int b = station.bolt_index(a.bolt);
    const config::Bolt* bolt = b >= 0 ? &station.bolts[static_cast<std::size_t>(b)] : nullptr;
    session::ToolLogRecord r;
    r.bolt = a.bolt;
    r.t = at(a.t_start);
    r.event = session::ToolLogEvent::Pset;
    r.pset = bolt ? bolt->pset : 0;
    log.write(r);
    r.event = session::ToolLogEvent::Enabled;
    log.write(r);
    // The rundown: the motor's piece of this attempt.
    while (next_piece < pieces.size() &&
           !(pieces[next_piece].label.motor == MotorActivity::Rundown &&
             pieces[next_piece].label.attempt == a.attempt)) {
      ++next_piece;
    }
    if (next_piece == pieces.size()) {
      next_piece = 0;
      continue;
    }
    const TrajectoryPiece& run = pieces[next_piece];
    r.t = at(run.start + kRunningLag);
    r.event = session::ToolLogEvent::Running;
    log.write(r);
    r.t = at(run.end() + kResultLag);
    r.event = session::ToolLogEvent::Result;
    r.ok = a.result_ok;
    const double target = bolt ? bolt->torque_nm : 0.0;
    r.torque_nm = a.result_ok ? target : 0.8 * target;
    r.angle_deg = a.result_ok ? 45.0 : 20.0;
    log.write(r);
    r.t += 1000;
    r.event = session::ToolLogEvent::Disabled;
    log.write(r);
  }
}

} // namespace

SimulationSummary simulate_session(const SimulationOptions& options) {
  Scenario sc = load_scenario(options.scenario);
  const std::filesystem::path station_file = options.station ? *options.station : sc.station;
  if (station_file.empty()) {
    throw config::ConfigError(options.scenario.string(), 0, "station",
                              "missing: name the station in the scenario or pass --station");
  }
  const config::Station station = config::load_station(station_file);
  if (options.ideal) {
    sc.make_ideal();
  }
  if (options.cycles) {
    if (*options.cycles < 1) {
      throw config::ConfigError(options.scenario.string(), 0, "cycles",
                                "--cycles must be at least 1");
    }
    sc.cycles = *options.cycles;
  }
  const PlannedSession plan = plan_session(station, sc, options.seed);

  std::filesystem::create_directories(options.out);
  SimulationSummary summary;
  summary.station_file = station_file;
  summary.duration_s = plan.trajectory.duration();
  summary.attempts = plan.attempts;
  summary.cycles = plan.cycles;

  write_text(options.out / "station.toml", config::format_station(station));
  const std::string origin = "# Simulated by `fastrack simulate` with --seed " +
                             std::to_string(options.seed) + (options.ideal ? " --ideal" : "") +
                             " from " + options.scenario.string();
  if (sc.cycles == 1 && !sc.operator_errors) {
    // The steps in the file are what the operator did: the file itself, noted.
    write_text(options.out / "scenario.toml",
               origin + "; the station is this session's station.toml.\n" +
                   read_text(options.scenario));
  } else {
    // Cycles or drawn steps: write out every step taken, so the n-th fasten or
    // attempt step is attempt n and this file (with the seed) plans this session.
    Scenario done = sc;
    done.station = "station.toml";
    done.cycles = 1;
    done.operator_errors.reset();
    done.steps = plan.steps;
    std::string original;
    std::istringstream lines(read_text(options.scenario));
    for (std::string line; std::getline(lines, line);) {
      original += "#   " + line + "\n";
    }
    write_text(options.out / "scenario.toml",
               origin + (options.cycles ? " --cycles " + std::to_string(*options.cycles) : "") +
                   ": every step the operator took, " + std::to_string(plan.cycles.size()) +
                   " cycle(s) in a row. The scenario it was drawn from:\n" + original +
                   format_scenario(done));
  }
  write_attempts(options.out / "attempts.csv", plan);
  if (std::any_of(plan.attempt_list.begin(), plan.attempt_list.end(),
                  [](const PlannedAttempt& a) { return a.expect_enable; })) {
    write_tool_log(options.out / "tool.log", station, plan);
  }
  write_imu_and_truth(options, station, sc, plan.trajectory, summary);
  write_can_log(options.out / "can.log", station, sc, plan.trajectory, options.seed, summary);
  return summary;
}

} // namespace fastrack::sim
