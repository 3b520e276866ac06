// `fastrack simulate`: plans the operator's session, samples the truth at the IMU
// rate and the balancer's SYNC rate, and streams a session folder (wire.md §4):
// station.toml, scenario.toml, imu.log, can.log, truth.csv.
#pragma once

#include <fastrack/config/station.hpp>
#include <fastrack/sim/imu_model.hpp>
#include <fastrack/sim/operator_model.hpp>
#include <fastrack/sim/scenario.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fastrack::sim {

/// The session clock's origin (wire.md §4 logs carry absolute seconds).
inline constexpr std::int64_t kSessionEpochSeconds = 1'700'000'000;

struct SimulationOptions {
  std::filesystem::path scenario;
  std::optional<std::filesystem::path> station; ///< overrides the scenario's `station`
  std::filesystem::path out;
  std::uint64_t seed = 1;
  bool ideal = false;        ///< every sensor error off
  std::optional<int> cycles; ///< overrides the scenario's `cycles`
};

struct SimulationSummary {
  std::filesystem::path station_file;
  double duration_s = 0.0;
  std::uint64_t imu_samples = 0;
  std::uint64_t can_frames = 0;
  std::uint64_t syncs = 0;
  std::uint64_t missing_tpdo = 0; ///< TPDO2 frames dropped
  std::uint32_t timer_start = 0;
  double timer_wrap_s = 0.0;           ///< session time of the GX2 timer wrap
  std::uint64_t saturated_samples = 0; ///< gyro samples with an axis at the limit
  int attempts = 0;
  std::vector<CycleOutcome> cycles;
  DrawnImuErrors imu_errors;
};

/// Writes the session into options.out (created if needed; existing session files
/// are overwritten): the wire.md §4 files plus attempts.csv, one row per attempt
/// (`attempt,cycle,bolt,kind,expect_enable,result,t_start,t_end`: kind due, done,
/// ahead or outside; result ok, nok or empty where the tool must not run; t on the
/// logs' clock, s, the contact's first and last instant). Throws
/// config::ConfigError for station and scenario errors.
SimulationSummary simulate_session(const SimulationOptions& options);

} // namespace fastrack::sim
