// A small station and a driver for the interlock: synthetic tracker states,
// fresh links, and the tool controller's answers, with time advancing 10 ms a step.
#pragma once

#include <fastrack/interlock/interlock.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace fastrack::interlock::testing {

inline config::Station make_station() {
  config::Station s;
  s.interlock.imu_stale_ms = 50.0; // the tests' timing is written for this limit
  s.name = "interlock-test";
  const double xs[] = {0.0, 0.1, 0.2, 0.3, 0.4};
  for (int i = 0; i < 5; ++i) {
    config::Bolt b;
    b.id = "B" + std::to_string(i + 1);
    b.position = {xs[i], 0.0, 0.0};
    b.axis = {0.0, 0.0, 1.0};
    b.torque_nm = 20.0 + i + 0.255; // 20.255 N·m -> 2026 cN·m (rounded)
    b.pset = 10 + i;
    b.tolerance = {config::ToleranceShape::Sphere, 0.012, 0.0, 10.0};
    s.bolts.push_back(b);
  }
  s.sequence = {"B1", "B2", "B3"};
  s.interlock.nok_retries = 2;
  return s;
}

inline constexpr TimeNs kStep = 10'000'000; // 10 ms

class InterlockTest : public ::testing::Test {
public: // the parameterised removals drive the fixture from outside
  config::Station station = make_station();
  Interlock il{station};
  TimeNs now = 1'000'000'000;
  std::vector<Event> last; // events of the last call
  bool imu_fresh = true;
  bool balancer_fresh = true;
  TimeNs imu_last = 0;
  TimeNs balancer_last = 0;

  static BoltIndex idx(const char* id) { return static_cast<BoltIndex>(id[1] - '1'); }

  Vec3 bolt_pos(BoltIndex b) const {
    const auto& p = station.bolts[static_cast<std::size_t>(b)].position;
    return {p[0], p[1], p[2]};
  }

  TrackState at(BoltIndex b) const { return at_point(bolt_pos(b)); }
  TrackState at_point(const Vec3& tip) const {
    TrackState s;
    s.tip = tip;
    s.tool_axis = Vec3(0, 0, 1);
    s.tip_sigma = 0.003;
    s.valid = true;
    return s;
  }
  TrackState away() const { return at_point(Vec3(0.05, 0.2, 0.1)); }

  LinkTimes links() {
    if (imu_fresh) {
      imu_last = now;
    }
    if (balancer_fresh) {
      balancer_last = now;
    }
    return {imu_last, balancer_last, LinkTimes{}.tool};
  }

  std::span<const Event> keep(std::span<const Event> e) {
    last.assign(e.begin(), e.end());
    return e;
  }

  // Each call advances time one step. Tool link: every call below that talks
  // to the tool refreshes it; track() keeps it fresh with a status poll, and runs the
  // daemon's periodic check of the step (the only update that judges staleness).
  void track(const TrackState& s) {
    now += kStep;
    std::vector<Event> all;
    auto e = il.update_track(s, now, links());
    all.assign(e.begin(), e.end());
    auto p = il.update_tool_status(status_now());
    all.insert(all.end(), p.begin(), p.end());
    auto w = il.update_links(now, links());
    all.insert(all.end(), w.begin(), w.end());
    last = all;
  }
  void tick(TimeNs dt) {
    now += dt;
    keep(il.update_links(now, links()));
  }
  bool tool_ready = true;
  bool tool_running = false;
  bool tool_fault = false;
  int pset_active = -1;
  bool echo_known = false; ///< report ENABLED_ECHO (as the Modbus controller does)
  ToolStatus status_now() const {
    ToolStatus st;
    st.echo_known = echo_known;
    st.enabled_echo = echo_known && il.command().enable && !tool_fault;
    st.t = now;
    st.ready = tool_ready;
    st.running = tool_running;
    st.fault = tool_fault;
    st.pset_active = pset_active;
    return st;
  }
  void status() {
    now += kStep;
    keep(il.update_tool_status(status_now()));
  }
  void command(OperatorCommand c) {
    now += kStep;
    keep(il.update_command(c, now));
  }
  /// The driver's readback of the current command, as the tool controller answers it.
  void readback(int active_offset = 0) {
    now += kStep;
    const ToolCommand& c = il.command();
    PsetReadback r;
    r.t = now;
    r.sequence_index = c.sequence_index;
    r.pset = c.pset;
    r.torque_cnm = c.torque_cnm;
    r.pset_active = c.pset + active_offset;
    r.torque_readback_cnm = c.torque_cnm;
    keep(il.update_pset_readback(r));
  }
  std::uint32_t result_seq = 100;
  void result(bool ok, int pset_offset = 0) {
    now += kStep;
    ToolResult r;
    r.t = now;
    r.result_seq = ++result_seq;
    r.ok = ok;
    r.final_torque_cnm = ok ? il.command().torque_cnm : 500;
    r.final_angle_ddeg = 1234;
    r.pset = il.command().pset + pset_offset;
    keep(il.update_tool_result(r));
  }
  /// A full rundown at the due bolt: RUNNING on, off, result, then a calm sample.
  void rundown(bool ok) {
    tool_running = true;
    status();
    tool_running = false;
    status();
    result(ok);
  }

  /// The operator takes the tool away for `ms` (default: past InterlockParams::departure_ms).
  void leave(double ms = 700.0) {
    for (double t = 0.0; t < ms; t += 10.0) {
      track(away());
    }
  }

  /// Cycle by command, tool ready, Pset confirmed, tip at the due bolt: enabled.
  void arm() {
    track(away());
    command(OperatorCommand::CycleStart);
    readback();
    track(at(il.status().due_bolt));
    ASSERT_TRUE(il.command().enable) << to_string(il.status().reason);
  }

  int count(EventKind k) const {
    return static_cast<int>(
        std::count_if(last.begin(), last.end(), [k](const Event& e) { return e.kind == k; }));
  }
  const Event* find(EventKind k) const {
    auto it = std::find_if(last.begin(), last.end(), [k](const Event& e) { return e.kind == k; });
    return it == last.end() ? nullptr : &*it;
  }
  bool has_fault(FaultKind f) const { return (il.status().faults & bit(f)) != 0; }
};

/// Axis tilted by `deg` from +z about x.
inline Vec3 tilted(double deg) {
  const double a = deg * std::numbers::pi / 180.0;
  return {0.0, -std::sin(a), std::cos(a)};
}

} // namespace fastrack::interlock::testing
