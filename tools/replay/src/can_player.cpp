#include <fastrack/replay/can_player.hpp>

#include <algorithm>

namespace fastrack::replay {
namespace {
constexpr std::size_t kMaxInFlight = 512; ///< frames queued at the endpoint at once
} // namespace

std::vector<RecordedFrame> load_recorded_can(const std::filesystem::path& can_log) {
  std::vector<RecordedFrame> frames;
  session::CanLogReader reader(can_log);
  session::CanLogRecord record;
  while (reader.next(record)) {
    frames.push_back({record.t, record.frame});
  }
  // candump logs are in time order; a merged log might not be: play it in time order.
  std::stable_sort(frames.begin(), frames.end(),
                   [](const RecordedFrame& a, const RecordedFrame& b) { return a.t < b.t; });
  return frames;
}

CanPlayer::CanPlayer(boost::asio::io_context& io, std::string_view endpoint,
                     const std::vector<RecordedFrame>& frames, const ReplayClock& clock)
    : frames_(frames)
    , clock_(clock)
    , endpoint_(balancer::open_can_endpoint(io, endpoint))
    , timer_(io) {}

void CanPlayer::start() {
  endpoint_->start([this](TimeNs, const protocol::CanFrame&) { ++heard_; },
                   [](const std::string&) {});
  arm();
}

int CanPlayer::withhold(FrameRule rule) {
  rules_.emplace(next_rule_, std::move(rule));
  return next_rule_++;
}

void CanPlayer::release(int rule) {
  rules_.erase(rule);
}

std::optional<std::chrono::system_clock::time_point>
CanPlayer::last_sent(const FrameRule& matching) const {
  std::optional<std::chrono::system_clock::time_point> last;
  protocol::CanFrame probe;
  for (std::uint32_t id = 0; id < sent_at_.size(); ++id) {
    probe.id = id;
    if (sent_at_[id] != std::chrono::system_clock::time_point{} && matching(probe) &&
        (!last || sent_at_[id] > *last)) {
      last = sent_at_[id];
    }
  }
  return last;
}

void CanPlayer::arm() {
  if (done()) {
    return;
  }
  timer_.expires_at(clock_.wall_at(frames_[next_].t));
  timer_.async_wait([this, alive = std::weak_ptr<int>(life_)](const boost::system::error_code& ec) {
    if (alive.expired() || ec) {
      return;
    }
    const TimeNs now = clock_.session_now();
    while (!done() && frames_[next_].t <= now) {
      const protocol::CanFrame& frame = frames_[next_++].frame;
      const bool withheld = std::any_of(rules_.begin(), rules_.end(),
                                        [&frame](const auto& rule) { return rule.second(frame); });
      if (withheld) {
        ++withheld_;
        continue;
      }
      endpoint_->send(frame);
      ++sent_;
      if (!frame.extended && frame.id < sent_at_.size()) {
        sent_at_[frame.id] = std::chrono::system_clock::now();
      }
    }
    arm();
  });
}

} // namespace fastrack::replay
