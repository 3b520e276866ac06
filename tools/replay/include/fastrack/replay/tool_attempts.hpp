// The operator's trigger of a session (truth.csv `attempt` rows) played against a
// simulated tool controller on the replay clock. The operator holds the trigger from
// the first to the last row of an attempt: it is pulled at the first row and, while
// the tool refuses, again every retry period until the last row — so a station that
// enables a little late still gets its rundown, and one that never enables gets none.
// Whether the tool runs is the simulator's decision (enabled, Pset selected, ...); it
// logs rundowns and refusals.
#pragma once

#include <fastrack/fusion/types.hpp>
#include <fastrack/replay/replay_clock.hpp>
#include <fastrack/toolsim/tool_simulator.hpp>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

#include <filesystem>
#include <memory>
#include <vector>

namespace fastrack::replay {

struct RecordedAttempt {
  TimeNs t = 0;     ///< first truth row of the attempt
  TimeNs t_end = 0; ///< last truth row of the attempt
  int attempt = 0;  ///< its number
  bool expect_enable = false;
};

/// One entry per attempt number, in time order; throws session::SessionError.
std::vector<RecordedAttempt> load_attempts(const std::filesystem::path& truth_csv);

class ToolAttemptPlayer {
public:
  ToolAttemptPlayer(boost::asio::io_context& io, toolsim::ToolSimulator& tool,
                    std::vector<RecordedAttempt> attempts, const ReplayClock& clock);
  void start();
  int pulled() const { return pulled_; }
  int ran() const { return ran_; }
  std::size_t size() const { return attempts_.size(); }

private:
  void arm();
  void pull();

  toolsim::ToolSimulator& tool_;
  std::vector<RecordedAttempt> attempts_;
  const ReplayClock& clock_;
  boost::asio::steady_timer timer_;
  std::size_t next_ = 0;
  TimeNs next_pull_ = 0; ///< session time of the next pull of attempts_[next_]
  int pulled_ = 0;
  int ran_ = 0;
  std::shared_ptr<int> life_ = std::make_shared<int>(0);
};

} // namespace fastrack::replay
