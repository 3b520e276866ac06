// The station's enable latency (issue 5 acceptance): from the arrival of the
// IMU packet whose interlock update turned the command to enable, to the
// moment the TOOL_ENABLE write request leaves the process (toolctl's
// ToolEnableSent::sent_at: just before modbus_write_bit is called).
//
// Samples go into a fixed ring (the last `capacity` enables; no growth over a
// shift); the summary is over that window, the counts over the whole run.
#pragma once

#include <fastrack/fusion/types.hpp>

#include <cstdint>
#include <optional>
#include <vector>

namespace fastrack::controller {

struct LatencySummary {
  std::uint64_t n = 0;         ///< enables measured since start
  std::uint64_t window = 0;    ///< of which the statistics cover the last `window`
  std::uint64_t unmatched = 0; ///< IMU-decided enables withdrawn before the request left
  std::uint64_t other = 0;     ///< enables decided on another input (readback, tool status)
  double median_ms = 0.0;      ///< lower median of the window
  double p99_ms = 0.0;         ///< nearest-rank 99th percentile of the window
  double max_ms = 0.0;
};

class EnableLatency {
public:
  /// Real-time ns per host-clock ns is 1 / time scale: samples are kept in real time.
  explicit EnableLatency(std::size_t capacity = 4096, double time_scale = 1.0);

  /// The command turned to enable on the IMU sample that arrived at `imu_arrival` (host clock).
  void enable_decided(TimeNs imu_arrival);
  /// The command turned to enable on an input that is not an IMU sample.
  void enable_decided_other();
  /// The command turned to disable: a pending decision will not be matched.
  void disable_decided();
  /// The driver reports the enable request sent at `sent_at` (host clock). Returns the
  /// latency in real-time ns if it matched a pending IMU decision.
  std::optional<TimeNs> enable_sent(TimeNs sent_at);

  LatencySummary summary() const;
  std::size_t capacity() const { return ring_.size(); }

private:
  double time_scale_;
  std::optional<TimeNs> pending_; ///< arrival of the deciding IMU sample
  bool pending_other_ = false;
  std::vector<TimeNs> ring_; ///< sized once
  std::size_t next_ = 0;
  std::uint64_t n_ = 0;
  std::uint64_t unmatched_ = 0;
  std::uint64_t other_ = 0;
  mutable std::vector<TimeNs> scratch_; ///< sized once; the summary sorts a copy here
};

} // namespace fastrack::controller
