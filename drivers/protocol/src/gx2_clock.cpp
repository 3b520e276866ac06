// Timer unwrapping and the device-to-host clock mapping (see gx2_clock.hpp).
#include <fastrack/protocol/gx2_clock.hpp>

#include <cmath>

namespace fastrack::gx2 {

std::uint64_t TimerUnwrapper::unwrap(std::uint32_t ticks) {
  if (last_) {
    // Forward distance mod 2^32: unsigned subtraction wraps exactly like the timer.
    unwrapped_ += static_cast<std::uint32_t>(ticks - *last_);
  } else {
    unwrapped_ = ticks;
  }
  last_ = ticks;
  return unwrapped_;
}

TimeNs ticks_to_ns(std::uint64_t ticks) {
  // Split into whole seconds and the remainder so ticks·1e9 cannot overflow.
  const std::uint64_t whole = ticks / kTicksPerSecond;
  const std::uint64_t rest = ticks % kTicksPerSecond;
  return static_cast<TimeNs>(whole * 1'000'000'000ULL + rest * 1'000'000'000ULL / kTicksPerSecond);
}

TimeNs DeviceClock::map(std::uint64_t unwrapped_ticks, TimeNs arrival) {
  const TimeNs device = ticks_to_ns(unwrapped_ticks);
  const TimeNs bound = arrival - wire_time_ - device; // offset ≤ this: taken before it arrived
  if (!offset_ || bound < *offset_) {
    offset_ = bound;
  }
  return device + *offset_;
}

ImuSample to_imu_sample(const Gx2Sample& sample, std::uint64_t unwrapped_ticks, TimeNs t,
                        TimeNs arrival, std::uint64_t seq) {
  ImuSample out;
  out.t = t;
  out.arrival = arrival;
  out.device_ticks = unwrapped_ticks;
  out.seq = seq;
  for (std::size_t k = 0; k < 3; ++k) {
    out.accel[k] = static_cast<double>(sample.accel_g[k]) * kMetresPerSecond2PerG;
    out.gyro[k] = static_cast<double>(sample.rate_rads[k]);
    out.mag[k] = static_cast<double>(sample.mag_gauss[k]);
  }
  out.has_mag = sample.command == AccelRateMag && std::isfinite(out.mag.x()) &&
                std::isfinite(out.mag.y()) && std::isfinite(out.mag.z());
  if (!out.has_mag) {
    out.mag = Vec3{};
  }
  return out;
}

} // namespace fastrack::gx2
