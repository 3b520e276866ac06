// The --fault plan of a replay on its clock (internal): each fault begins and ends at
// its session time, acts on the device it names and says so on the replay's stdout and
// in the tool log.
#pragma once

#include <fastrack/replay/can_player.hpp>
#include <fastrack/replay/fault_plan.hpp>
#include <fastrack/replay/replay_clock.hpp>
#include <fastrack/replay/virtual_gx2.hpp>
#include <fastrack/toolsim/tool_simulator.hpp>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

#include <list>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace fastrack::replay {

/// The devices a fault may act on; null when the replay does not run that one.
struct FaultTargets {
  VirtualGx2* gx2 = nullptr;
  CanPlayer* can = nullptr;
  toolsim::ToolSimulator* tool = nullptr;
};

/// Throws std::invalid_argument if a fault names a device the replay does not run.
void check_faults(const std::vector<FaultSpec>& faults, const FaultTargets& targets);

class FaultInjector {
public:
  FaultInjector(boost::asio::io_context& io, std::vector<FaultSpec> faults, FaultTargets targets,
                const ReplayClock& clock, std::ostream& events);
  void start();
  int applied() const { return applied_; }

private:
  struct Active {
    FaultSpec spec;
    int can_rule = -1;
  };
  void schedule(TimeNs at, const std::function<void()>& action);
  void begin(Active& fault);
  void end(Active& fault);
  /// One line on the replay's stdout and in the tool log; `extra`: more JSON fields.
  void report(const FaultSpec& spec, const char* phase, const std::string& extra = {});

  boost::asio::io_context& io_;
  std::list<Active> faults_;
  FaultTargets targets_;
  const ReplayClock& clock_;
  std::ostream& events_;
  std::list<boost::asio::steady_timer> timers_;
  int applied_ = 0;
  std::shared_ptr<int> life_ = std::make_shared<int>(0);
};

} // namespace fastrack::replay
