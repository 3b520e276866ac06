// fastrack simulate: write a simulated session folder (wire.md §4) from a station and a
// scenario, deterministic per seed.
#include "subcommand.hpp"

#include <fastrack/core/units.hpp>
#include <fastrack/sim/session_simulator.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>

namespace fastrack::tools {
namespace {

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) {
    out += (out.empty() ? "" : " ") + s;
  }
  return out.empty() ? "-" : out;
}

int run_simulate(const sim::SimulationOptions& options) {
  const sim::SimulationSummary s = sim::simulate_session(options);
  std::printf(
      "session %s: %.1f s, %llu IMU samples, %llu SYNCs, %llu CAN frames\n",
      options.out.string().c_str(), s.duration_s, static_cast<unsigned long long>(s.imu_samples),
      static_cast<unsigned long long>(s.syncs), static_cast<unsigned long long>(s.can_frames));
  std::printf("station %s, seed %llu%s\n", s.station_file.string().c_str(),
              static_cast<unsigned long long>(options.seed),
              options.ideal ? ", ideal sensors" : "");
  if (s.cycles.size() == 1) {
    std::printf("attempts %d, fastened: %s, open: %s\n", s.attempts,
                join(s.cycles[0].fastened).c_str(), join(s.cycles[0].open).c_str());
  } else {
    std::size_t complete = 0;
    for (const auto& c : s.cycles) {
      complete += c.open.empty() ? 1U : 0U;
    }
    std::printf("%zu cycles (%zu complete), attempts %d\n", s.cycles.size(), complete, s.attempts);
    for (std::size_t i = 0; i < s.cycles.size(); ++i) {
      const auto& c = s.cycles[i];
      std::printf("cycle %zu: attempts %d..%d, fastened: %s, open: %s\n", i + 1, c.first_attempt,
                  c.first_attempt + c.attempts - 1, join(c.fastened).c_str(), join(c.open).c_str());
    }
  }
  std::printf("GX2 timer starts at %u, wraps at %.2f s; %llu gyro samples saturated; "
              "%llu TPDO2 missing\n",
              s.timer_start, s.timer_wrap_s, static_cast<unsigned long long>(s.saturated_samples),
              static_cast<unsigned long long>(s.missing_tpdo));
  const auto& e = s.imu_errors;
  std::printf("drawn gyro bias [%.4f %.4f %.4f] °/s, accel bias [%.4f %.4f %.4f] m/s²\n",
              e.gyro_bias[0] * kDegPerRad, e.gyro_bias[1] * kDegPerRad, e.gyro_bias[2] * kDegPerRad,
              e.accel_bias[0], e.accel_bias[1], e.accel_bias[2]);
  return 0;
}

const RegisterSubcommand reg{
    "simulate", "Write a simulated session (imu.log, can.log, truth.csv) from a scenario",
    [](CLI::App& app) -> std::function<int()> {
      auto options = std::make_shared<sim::SimulationOptions>();
      auto station = std::make_shared<std::string>();
      app.add_option("--scenario", options->scenario, "scenario file (TOML)")->required();
      app.add_option("--station", *station,
                     "station file (default: the scenario's `station`, relative to it)");
      app.add_option("--seed", options->seed, "random seed; the same seed gives the same files")
          ->default_val(1);
      app.add_option("--out", options->out, "session folder to write")->required();
      app.add_flag("--ideal", options->ideal, "no sensor errors (physics checks)");
      auto cycles = std::make_shared<int>(0);
      app.add_option("--cycles", *cycles,
                     "repeat the scenario's cycle N times, the tool resting in its holder in "
                     "between (default: the scenario's `cycles`, else 1)")
          ->check(CLI::Range(1, 100000));
      return [options, station, cycles]() {
        if (!station->empty()) {
          options->station = *station;
        }
        if (*cycles > 0) {
          options->cycles = *cycles;
        }
        return run_simulate(*options);
      };
    }};

} // namespace
} // namespace fastrack::tools
