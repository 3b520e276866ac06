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
    if (!row.attempt) {
      continue;
    }
    if (seen.insert(*row.attempt).second) {
      attempts.push_back({row.t, row.t, *row.attempt, row.expect_enable.value_or(false)});
    } else if (!attempts.empty() && attempts.back().attempt == *row.attempt) {
      attempts.back().t_end = row.t;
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
  if (!attempts_.empty()) {
    next_pull_ = attempts_.front().t;
  }
  arm();
}

namespace {
// How often a held trigger is tried again while the tool refuses.
constexpr TimeNs kRetryPeriod = 50'000'000;
} // namespace

void ToolAttemptPlayer::arm() {
  if (next_ >= attempts_.size()) {
    return;
  }
  timer_.expires_at(clock_.wall_at(next_pull_));
  timer_.async_wait([this, alive = std::weak_ptr<int>(life_)](const boost::system::error_code& ec) {
    if (alive.expired() || ec) {
      return;
    }
    pull();
    arm();
  });
}

void ToolAttemptPlayer::pull() {
  const RecordedAttempt& attempt = attempts_[next_];
  if (next_pull_ == attempt.t) {
    ++pulled_;
  }
  // The outcome of a rundown that runs: OK (truth.csv records no torque result).
  const bool ran = tool_.trigger_attempt(true);
  if (ran) {
    ++ran_;
  }
  if (!ran && next_pull_ + kRetryPeriod <= attempt.t_end) {
    next_pull_ += kRetryPeriod;
    return;
  }
  ++next_;
  if (next_ < attempts_.size()) {
    next_pull_ = attempts_[next_].t;
  }
}

} // namespace fastrack::replay
