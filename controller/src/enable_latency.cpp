#include "enable_latency.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fastrack::controller {

EnableLatency::EnableLatency(std::size_t capacity, double time_scale)
    : time_scale_(time_scale)
    , ring_(capacity, 0)
    , scratch_(capacity, 0) {
  if (capacity == 0) {
    throw std::invalid_argument("enable latency: capacity must be > 0");
  }
  if (!(time_scale > 0.0)) {
    throw std::invalid_argument("enable latency: time scale must be > 0");
  }
}

void EnableLatency::enable_decided(TimeNs imu_arrival) {
  if (pending_) {
    ++unmatched_; // decided twice without a request in between: the first never left
  }
  pending_ = imu_arrival;
  pending_other_ = false;
}

void EnableLatency::enable_decided_other() {
  if (pending_) {
    ++unmatched_;
  }
  pending_.reset();
  pending_other_ = true;
}

void EnableLatency::disable_decided() {
  if (pending_) {
    ++unmatched_;
  }
  pending_.reset();
  pending_other_ = false;
}

std::optional<TimeNs> EnableLatency::enable_sent(TimeNs sent_at) {
  if (pending_other_) {
    pending_other_ = false;
    ++other_;
    return std::nullopt;
  }
  if (!pending_) {
    return std::nullopt; // the driver's own re-enable, or one already counted
  }
  const auto latency =
      static_cast<TimeNs>(std::llround(static_cast<double>(sent_at - *pending_) / time_scale_));
  pending_.reset();
  ring_[next_] = latency;
  next_ = (next_ + 1) % ring_.size();
  ++n_;
  return latency;
}

LatencySummary EnableLatency::summary() const {
  LatencySummary s;
  s.n = n_;
  s.unmatched = unmatched_;
  s.other = other_;
  const std::size_t count = static_cast<std::size_t>(std::min<std::uint64_t>(n_, ring_.size()));
  s.window = count;
  if (count == 0) {
    return s;
  }
  std::copy_n(ring_.begin(), count, scratch_.begin());
  const auto begin = scratch_.begin();
  const auto end = begin + static_cast<std::ptrdiff_t>(count);
  std::sort(begin, end);
  const auto at = [&](std::size_t i) { return static_cast<double>(scratch_[i]) / 1e6; };
  s.median_ms = at((count - 1) / 2);
  // Nearest rank: the smallest value with at least 99% of the samples at or below it.
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(count)));
  s.p99_ms = at(std::max<std::size_t>(rank, 1) - 1);
  s.max_ms = at(count - 1);
  return s;
}

} // namespace fastrack::controller
