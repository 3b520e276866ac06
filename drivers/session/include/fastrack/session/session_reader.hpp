// A session folder (wire.md §4) read as streams of seam types: imu.log -> ImuSample
// (rx chunks -> Gx2StreamParser -> TimerUnwrapper -> DeviceClock -> ImuSample) and
// can.log -> PositionSample (BalancerAssembler). Streaming: memory does not grow with
// the file.
#pragma once

#include <fastrack/core/samples.hpp>
#include <fastrack/protocol/balancer.hpp>
#include <fastrack/protocol/gx2.hpp>
#include <fastrack/session/can_log.hpp>
#include <fastrack/session/imu_log.hpp>

#include <cstddef>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <optional>

namespace fastrack::session {

struct SessionFiles {
  std::filesystem::path dir;
  std::filesystem::path station;                  ///< station.toml
  std::filesystem::path imu_log;                  ///< imu.log
  std::filesystem::path can_log;                  ///< can.log
  std::optional<std::filesystem::path> truth_csv; ///< truth.csv, reference sessions only
  std::optional<std::filesystem::path> scenario;  ///< scenario.toml, simulated sessions only
  std::optional<std::filesystem::path> tool_log;  ///< tool.log, when a tool controller ran
};

/// Finds the files of the session in `dir`; throws SessionError naming the first
/// required file (station.toml, imu.log, can.log) that is missing.
SessionFiles locate(const std::filesystem::path& dir);

struct SessionImuOptions {
  /// Transmission time of one packet, subtracted from arrival by the DeviceClock
  /// (gx2::wire_time_ns(43, baud) for 0xCB); 0 = none.
  TimeNs wire_time = 0;
};

class SessionImuStream {
public:
  explicit SessionImuStream(const std::filesystem::path& imu_log, SessionImuOptions options = {});
  /// Next inertial sample (0xC2 / 0xCB); other replies and tx chunks are counted and
  /// passed over. arrival = time of the chunk that completed the packet.
  bool next(ImuSample& sample);

  const gx2::Gx2StreamParser::Counters& counters() const { return parser_.counters(); }
  std::uint64_t other_replies() const { return other_replies_; } ///< non-sample replies
  std::uint64_t tx_chunks() const { return tx_chunks_; }
  /// Bytes left in the parser at the end (an incomplete last packet).
  std::size_t pending_bytes() const { return parser_.pending(); }
  const ImuLogReader& reader() const { return reader_; }

private:
  ImuLogReader reader_;
  ImuLogChunk chunk_;
  gx2::Gx2StreamParser parser_;
  gx2::TimerUnwrapper unwrapper_;
  gx2::DeviceClock clock_;
  std::deque<ImuSample> ready_;
  std::uint64_t seq_ = 0;
  std::uint64_t other_replies_ = 0;
  std::uint64_t tx_chunks_ = 0;
};

class SessionPositionStream {
public:
  SessionPositionStream(const std::filesystem::path& can_log,
                        const protocol::BalancerGeometry& geometry);
  /// Next complete SYNC cycle (t = SYNC time; `valid` from the assembler's check).
  bool next(PositionSample& sample);
  const protocol::BalancerAssembler& assembler() const { return assembler_; }
  const CanLogReader& reader() const { return reader_; }

private:
  CanLogReader reader_;
  CanLogRecord record_;
  protocol::BalancerAssembler assembler_;
};

} // namespace fastrack::session
