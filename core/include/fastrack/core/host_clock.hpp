// The station's one host clock (architecture.md, "Time is one monotonic clock
// (ns)"): every driver stamps arrivals with it and stationd judges freshness
// with it. It is CLOCK_MONOTONIC (std::chrono::steady_clock) unless a replay
// runs the devices faster than real time: then stationd sets a time scale X
// once at start-up and the clock runs X times the steady clock from that
// moment, so device timers, CAN arrivals, Modbus exchanges and the staleness
// limits all stay in session time. It lives in core/ with the seam types, which
// every layer links; it reads a clock, it does no I/O.
#pragma once

#include <fastrack/core/time.hpp>

#include <chrono>

namespace fastrack::host_clock {

/// Now on the host clock, ns.
TimeNs now();

/// For replayed sessions only (must equal `fastrack replay --speed`): from
/// this call on, now() advances `scale` ns per steady ns. Call once, before
/// any thread that reads the clock starts. Throws std::invalid_argument unless
/// 0 < scale ≤ 1000 and finite.
void set_time_scale(double scale);
double time_scale();

/// The steady-clock instant at which now() reads `t` (to wait for a host-clock deadline).
std::chrono::steady_clock::time_point to_steady(TimeNs t);
/// How long the steady clock takes to cover a host-clock span (a timer's period).
std::chrono::nanoseconds to_real(TimeNs span);

} // namespace fastrack::host_clock
