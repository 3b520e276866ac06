#include <fastrack/replay/tool_attempts.hpp>
#include <fastrack/session/truth_csv.hpp>

#include <set>

namespace fastrack::replay {

std::vector<RecordedAttempt> load_attempts(const std::filesystem::path& truth_csv) {
  std::vector<RecordedAttempt> attempts;
  std::set<int> seen;
  session::TruthReader reader(truth_csv);
  session::TruthRow row;
  while (reader.next(row)) {
    if (row.attempt && seen.insert(*row.attempt).second) {
      attempts.push_back({row.t, *row.attempt, row.expect_enable.value_or(false)});
    }
  }
  return attempts;
}

ToolAttemptPlayer::ToolAttemptPlayer(boost::asio::io_context& io, toolsim::ToolSimulator& tool,
                                     std::vector<RecordedAttempt> attempts,
                                     const ReplayClock& clock)
    : tool_(tool)
    , attempts_(std::move(attempts))
    , clock_(clock)
    , timer_(io) {}

void ToolAttemptPlayer::start() {
  arm();
}

void ToolAttemptPlayer::arm() {
  if (next_ >= attempts_.size()) {
    return;
  }
  timer_.expires_at(clock_.wall_at(attempts_[next_].t));
  timer_.async_wait([this, alive = std::weak_ptr<int>(life_)](const boost::system::error_code& ec) {
    if (alive.expired() || ec) {
      return;
    }
    ++pulled_;
    // The outcome of a rundown that runs: OK (truth.csv records no torque result).
    if (tool_.trigger_attempt(true)) {
      ++ran_;
    }
    ++next_;
    arm();
  });
}

} // namespace fastrack::replay
