// A session's can.log played onto a CAN bus as one more client: every frame at its
// recorded time on the replay clock (SYNC included: in a replay the log is the SYNC
// producer). Frames from others on the bus (the daemon's NMT start) are read and let go.
#pragma once

#include <fastrack/balancer/can_endpoint.hpp>
#include <fastrack/replay/replay_clock.hpp>
#include <fastrack/session/can_log.hpp>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fastrack::replay {

struct RecordedFrame {
  TimeNs t = 0;
  protocol::CanFrame frame;
};

/// Reads can.log whole; throws session::SessionError naming file and line.
std::vector<RecordedFrame> load_recorded_can(const std::filesystem::path& can_log);

class CanPlayer {
public:
  /// Connects to the bus (throws balancer::CanEndpointError).
  CanPlayer(boost::asio::io_context& io, std::string_view endpoint,
            const std::vector<RecordedFrame>& frames, const ReplayClock& clock);
  void start();

  /// Frames for which `rule` is true are withheld (not sent, counted) until the rule is
  /// removed: fault injection (a lost heartbeat, missing PDOs). Returns the rule's id.
  using FrameRule = std::function<bool(const protocol::CanFrame&)>;
  int withhold(FrameRule rule);
  void release(int rule);
  /// When the last frame with an 11-bit id for which `matching` is true was handed to the
  /// bus (wall clock), none if no such frame was sent: a drill measures from the last
  /// heartbeat a node really sent, not from the moment the fault began.
  std::optional<std::chrono::system_clock::time_point> last_sent(const FrameRule& matching) const;

  std::uint64_t frames_sent() const { return sent_; }
  std::uint64_t frames_withheld() const { return withheld_; }
  std::uint64_t frames_heard() const { return heard_; }
  /// Every frame handed to the bus (none still queued).
  bool done() const { return next_ >= frames_.size(); }
  bool drained() const { return done() && endpoint_->queued() == 0; }
  const balancer::CanEndpoint& endpoint() const { return *endpoint_; }

private:
  void arm();

  const std::vector<RecordedFrame>& frames_;
  const ReplayClock& clock_;
  std::unique_ptr<balancer::CanEndpoint> endpoint_;
  boost::asio::steady_timer timer_;
  std::size_t next_ = 0;
  std::uint64_t sent_ = 0;
  std::uint64_t heard_ = 0;
  std::uint64_t withheld_ = 0;
  std::map<int, FrameRule> rules_;
  /// Per 11-bit id: the wall time of its last frame sent (epoch 0: none yet).
  std::array<std::chrono::system_clock::time_point, 0x800> sent_at_{};
  int next_rule_ = 0;
  std::shared_ptr<int> life_ = std::make_shared<int>(0);
};

} // namespace fastrack::replay
