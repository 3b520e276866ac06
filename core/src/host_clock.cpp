#include <fastrack/core/host_clock.hpp>

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fastrack::host_clock {
namespace {

// now() = host_origin + (steady − steady_origin) · scale. Set once before the
// threads start; atomics so that a reader on another thread never sees a torn value.
std::atomic<double> g_scale{1.0};
std::atomic<TimeNs> g_steady_origin{0};
std::atomic<TimeNs> g_host_origin{0};

TimeNs steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

TimeNs scaled(TimeNs span, double scale) {
  if (scale == 1.0) {
    return span; // exact: the clock of a line station is CLOCK_MONOTONIC itself
  }
  // A 1-hour session at x20 is 7.2e13 ns: well inside double's exact integer range.
  return static_cast<TimeNs>(std::llround(static_cast<double>(span) * scale));
}

} // namespace

TimeNs now() {
  return g_host_origin.load(std::memory_order_relaxed) +
         scaled(steady_ns() - g_steady_origin.load(std::memory_order_relaxed),
                g_scale.load(std::memory_order_relaxed));
}

void set_time_scale(double scale) {
  if (!std::isfinite(scale) || !(scale > 0.0) || scale > 1000.0) {
    throw std::invalid_argument("time scale " + std::to_string(scale) +
                                " must be a number in (0, 1000]");
  }
  // Re-anchored at this instant, so now() stays continuous and monotonic.
  const TimeNs host = now();
  g_steady_origin.store(steady_ns(), std::memory_order_relaxed);
  g_host_origin.store(host, std::memory_order_relaxed);
  g_scale.store(scale, std::memory_order_relaxed);
}

double time_scale() {
  return g_scale.load(std::memory_order_relaxed);
}

std::chrono::steady_clock::time_point to_steady(TimeNs t) {
  const TimeNs span = t - g_host_origin.load(std::memory_order_relaxed);
  const TimeNs steady = g_steady_origin.load(std::memory_order_relaxed) +
                        scaled(span, 1.0 / g_scale.load(std::memory_order_relaxed));
  return std::chrono::steady_clock::time_point(std::chrono::nanoseconds(steady));
}

std::chrono::nanoseconds to_real(TimeNs span) {
  return std::chrono::nanoseconds(scaled(span, 1.0 / g_scale.load(std::memory_order_relaxed)));
}

} // namespace fastrack::host_clock
