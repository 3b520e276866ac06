#include "fault_injector.hpp"

#include <fastrack/toolsim/wall_seconds.hpp>

#include <chrono>
#include <cstdio>
#include <stdexcept>

namespace fastrack::replay {

namespace {

// CANopen predefined connection set (CiA 301): NMT error control (heartbeat) 0x700 + node,
// TPDO2 0x280 + node — the balancer's position PDOs (wire.md §2).
constexpr std::uint32_t kHeartbeatBase = 0x700;
constexpr std::uint32_t kTpdo2Base = 0x280;

bool in_range(const protocol::CanFrame& f, std::uint32_t base) {
  return !f.extended && !f.error && f.id > base && f.id <= base + 0x7F;
}

} // namespace

void check_faults(const std::vector<FaultSpec>& faults, const FaultTargets& targets) {
  for (const FaultSpec& f : faults) {
    const char* needs = nullptr;
    if (f.kind == FaultKind::ImuStop && targets.gx2 == nullptr) {
      needs = "--imu-link";
    } else if ((f.kind == FaultKind::HeartbeatStop || f.kind == FaultKind::TpdoStop) &&
               targets.can == nullptr) {
      needs = "--can";
    } else if ((f.kind == FaultKind::ToolDown || f.kind == FaultKind::ToolSilent) &&
               targets.tool == nullptr) {
      needs = "--tool";
    }
    if (needs != nullptr) {
      throw std::invalid_argument("--fault '" + f.text + "': " + to_string(f.kind) + " needs " +
                                  needs);
    }
  }
}

FaultInjector::FaultInjector(boost::asio::io_context& io, std::vector<FaultSpec> faults,
                             FaultTargets targets, const ReplayClock& clock, std::ostream& events)
    : io_(io)
    , targets_(targets)
    , clock_(clock)
    , events_(events) {
  check_faults(faults, targets_);
  for (FaultSpec& f : faults) {
    faults_.push_back(Active{std::move(f), -1});
  }
}

void FaultInjector::start() {
  for (Active& fault : faults_) {
    const TimeNs at = clock_.session_start() + static_cast<TimeNs>(fault.spec.at_s * 1e9);
    schedule(at, [this, &fault] { begin(fault); });
    if (fault.spec.duration) {
      schedule(at + static_cast<TimeNs>(*fault.spec.duration * 1e9),
               [this, &fault] { end(fault); });
    }
  }
}

void FaultInjector::schedule(TimeNs at, const std::function<void()>& action) {
  boost::asio::steady_timer& timer = timers_.emplace_back(io_);
  timer.expires_at(clock_.wall_at(at));
  timer.async_wait(
      [action, alive = std::weak_ptr<int>(life_)](const boost::system::error_code& ec) {
        if (!alive.expired() && !ec) {
          action();
        }
      });
}

void FaultInjector::begin(Active& fault) {
  const FaultSpec& f = fault.spec;
  switch (f.kind) {
  case FaultKind::ImuStop:
    targets_.gx2->set_silent(true);
    break;
  case FaultKind::HeartbeatStop: {
    const CanPlayer::FrameRule heartbeat = [node = f.node](const protocol::CanFrame& frame) {
      return node ? (!frame.extended && frame.id == kHeartbeatBase + static_cast<unsigned>(*node))
                  : in_range(frame, kHeartbeatBase);
    };
    fault.can_rule = targets_.can->withhold(heartbeat);
    // The stream stopped with the last heartbeat sent (up to a producer period before
    // now): the drills measure the consumer's reaction from there.
    if (const auto last = targets_.can->last_sent(heartbeat)) {
      report(f, "begin", ",\"last_sent\":" + toolsim::wall_seconds(*last));
      return;
    }
    break;
  }
  case FaultKind::TpdoStop:
    fault.can_rule = targets_.can->withhold(
        [](const protocol::CanFrame& frame) { return in_range(frame, kTpdo2Base); });
    break;
  case FaultKind::ToolDown:
    targets_.tool->set_down(true);
    break;
  case FaultKind::ToolSilent:
    // The end() below lifts it; without a duration it lasts to the end of the replay.
    targets_.tool->silence_for(f.duration ? *f.duration * 1e3 + 1e3 : 1e9);
    break;
  }
  report(f, "begin");
}

void FaultInjector::end(Active& fault) {
  const FaultSpec& f = fault.spec;
  switch (f.kind) {
  case FaultKind::ImuStop:
    targets_.gx2->set_silent(false);
    break;
  case FaultKind::HeartbeatStop:
  case FaultKind::TpdoStop:
    targets_.can->release(fault.can_rule);
    break;
  case FaultKind::ToolDown:
    targets_.tool->set_down(false);
    break;
  case FaultKind::ToolSilent:
    targets_.tool->silence_for(0.0);
    break;
  }
  report(f, "end");
}

void FaultInjector::report(const FaultSpec& spec, const char* phase, const std::string& extra) {
  ++applied_;
  std::string fields =
      std::string(",\"kind\":\"") + to_string(spec.kind) + "\",\"phase\":\"" + phase + "\"";
  if (spec.node) {
    fields += ",\"node\":" + std::to_string(*spec.node);
  }
  fields += extra;
  events_ << "{\"t\":" << toolsim::wall_seconds_now() << ",\"event\":\"fault\"" << fields << "}"
          << std::endl;
  if (targets_.tool != nullptr) {
    targets_.tool->log_event("fault", fields);
  }
}

} // namespace fastrack::replay
