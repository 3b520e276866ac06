// Time of 3DM-GX2 samples: the device's uint32 timer (19,660,800 ticks/s, wraps every
// 2^32 ticks = 218.45 s) unwrapped, and mapped onto the host (or session) clock.
#pragma once

#include <fastrack/core/samples.hpp>
#include <fastrack/protocol/gx2_packet.hpp>

#include <cstdint>
#include <optional>

namespace fastrack::gx2 {

/// Unwraps the 32-bit timer into a 64-bit tick count. The first value is returned as
/// is; every later one adds the forward distance (mod 2^32) from the previous one, so
/// the result never decreases (a device reset shows up as a forward jump).
class TimerUnwrapper {
public:
  std::uint64_t unwrap(std::uint32_t ticks);
  void reset() { last_.reset(); }

private:
  std::optional<std::uint32_t> last_;
  std::uint64_t unwrapped_ = 0;
};

/// Ticks -> ns, exact integer arithmetic (no overflow for any uint64 tick count
/// below ~2.9e11 s).
TimeNs ticks_to_ns(std::uint64_t ticks);

/// Maps device time onto the host clock.
///
/// The device stamps each sample with its timer when it takes it; the host knows
/// only when the bytes arrived. Arrival = taken + wire time + latency ≥ taken, so
/// with device time d (ns since the device's epoch) and arrival a on the host clock,
/// the host-minus-device offset is bounded above by every (a − d − wire) seen. The
/// running minimum of those bounds is the estimate of the offset with the smallest
/// latency observed: t = d + offset. `wire_time` is the packet's own transmission
/// time (gx2::wire_time_ns); 0 makes t the arrival of the least-delayed packet.
///
/// Properties: t ≤ a − wire for every sample; the sample spacing is the device's
/// own (the offset only moves when a packet is less delayed than all earlier ones,
/// by that improvement, so t can step back by at most the first packets' excess
/// latency). Drift between the two clocks is not modelled: a device clock slower
/// than the host's leaves the offset at its early minimum (tens of ppm, i.e. tens of
/// µs per second of session).
class DeviceClock {
public:
  explicit DeviceClock(TimeNs wire_time = 0)
      : wire_time_(wire_time) {}

  /// Sample instant on the host clock for unwrapped device ticks that arrived at `arrival`.
  TimeNs map(std::uint64_t unwrapped_ticks, TimeNs arrival);

  /// Current offset (host − device), if any sample was seen.
  std::optional<TimeNs> offset() const { return offset_; }
  void reset() { offset_.reset(); }

private:
  TimeNs wire_time_;
  std::optional<TimeNs> offset_;
};

/// GX2 sample -> seam type: g -> m/s² (× 9.80665); has_mag false for 0xC2 or any NaN field.
ImuSample to_imu_sample(const Gx2Sample& sample, std::uint64_t unwrapped_ticks, TimeNs t,
                        TimeNs arrival, std::uint64_t seq);

} // namespace fastrack::gx2
