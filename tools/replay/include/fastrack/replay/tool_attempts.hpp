// The operator's trigger of a session (truth.csv `attempt` rows) played against a
// simulated tool controller on the replay clock. The operator holds the trigger from
// the first to the last row of an attempt: it is pulled at the first row and, while
// the tool refuses, again every retry period until the last row — so a station that
// enables a little late still gets its rundown, and one that never enables gets none.
// Whether the tool runs is the simulator's decision (enabled, Pset selected, ...); it
// logs rundowns and refusals, and this player adds one "attempt" line per attempt when
// its window ends (what H4's acceptance scoring reads; keep the field names).
#pragma once

#include <fastrack/core/time.hpp>
#include <fastrack/replay/replay_clock.hpp>
#include <fastrack/toolsim/tool_simulator.hpp>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace fastrack::replay {

struct RecordedAttempt {
  TimeNs t = 0;     ///< first truth row of the attempt
  TimeNs t_end = 0; ///< last truth row of the attempt
  int attempt = 0;  ///< its number
  bool expect_enable = false;
  std::string bolt; ///< truth.csv's bolt at the attempt's rows ("" if none)
  bool ok = true;   ///< the result if the tool runs (scenario.toml; OK without one)
};

/// One entry per attempt number, in time order; throws session::SessionError.
std::vector<RecordedAttempt> load_attempts(const std::filesystem::path& truth_csv);

/// The results a simulated session's scenario.toml gives its attempts: tools/sim numbers
/// the fasten and attempt steps 1, 2, ... in file order (operator_model.cpp), so the n-th
/// such step is truth.csv's attempt n; a fasten step has its `result`, an attempt step
/// (a bolt not due: nothing should run) is OK. Sets `ok` of every attempt; throws
/// config::ConfigError from the scenario loader, or std::runtime_error naming the file
/// when truth.csv has an attempt number the scenario has no step for.
void apply_scenario_results(std::vector<RecordedAttempt>& attempts,
                            const std::filesystem::path& scenario_toml);

class ToolAttemptPlayer {
public:
  ToolAttemptPlayer(boost::asio::io_context& io, toolsim::ToolSimulator& tool,
                    std::vector<RecordedAttempt> attempts, const ReplayClock& clock);
  void start();
  int pulled() const { return pulled_; }
  int ran() const { return ran_; }
  std::size_t size() const { return attempts_.size(); }

private:
  /// The attempt under way: what its summary line reports.
  struct Window {
    int pulls = 0;
    bool ran = false;
    bool first_pull_ran = false;
    double delay_ms = -1.0;
    std::chrono::steady_clock::time_point first_pull;
  };

  void arm();
  void pull();
  void close_window();

  toolsim::ToolSimulator& tool_;
  std::vector<RecordedAttempt> attempts_;
  const ReplayClock& clock_;
  boost::asio::steady_timer timer_;
  std::size_t next_ = 0;
  TimeNs next_pull_ = 0; ///< session time of the next pull of attempts_[next_]
  bool open_ = false;    ///< attempts_[next_] has had its first pull
  bool closing_ = false; ///< the next timer closes the window (no more pulls)
  Window window_;
  int pulled_ = 0;
  int ran_ = 0;
  std::shared_ptr<int> life_ = std::make_shared<int>(0);
};

} // namespace fastrack::replay
