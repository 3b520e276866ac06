// The controller side of Open Protocol over TCP (open-protocol.md), over the simulator's one
// ToolModel: MID 0042 / 0043 write TOOL_ENABLE, 0018 the Pset (and the torque that Pset
// holds), 0050 the part id; a finished rundown becomes a 0061 (rev 1 or 2, as subscribed) to
// the subscribed client, resent when its ack (0062, or 9997 in link-level mode) does not come,
// and after result_resends the link is dropped; 0064 serves the results kept since start.
// One client at a time (a second gets 0004 error 96); a live session feeds the model's
// watchdog, so a client that goes away leaves the tool disabled after watchdog_timeout_ms.
// Every message received and every 0061 sent is a line of the log ("op_rx", "op_result").
#include "listen_socket.hpp"
#include "sim_server.hpp"
#include "tool_model.hpp"

#include <fastrack/toolctl/open_protocol.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <fcntl.h>
#include <map>
#include <mutex>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <optional>
#include <stdexcept>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

namespace fastrack::toolsim {

namespace {

using toolctl::OpMessage;
namespace mid = toolctl::mid;
namespace op = toolctl::op;

TimeNs steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
TimeNs from_ms(double ms) {
  return static_cast<TimeNs>(ms * 1e6);
}
constexpr long kTickUs = 10000;

std::string timestamp_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::array<char, 32> text{};
  std::strftime(text.data(), text.size(), "%Y-%m-%d:%H:%M:%S", &tm);
  return text.data();
}

/// One connected integrator.
struct Client {
  int fd = -1;
  int id = 0;
  toolctl::OpFramer framer;
  bool started = false;            ///< 0001/0002 done
  bool pending_link_level = false; ///< link level from the message after 0002 on
  bool link_level = false;
  int tx_sequence = 0;
  int rx_expected = 1;
  int rx_last = 0;
  int rx_last_mid = 0;
  TimeNs last_rx = 0;
  bool first_command_seen = false;

  struct Out {
    OpMessage message;
    TimeNs due = 0;
  };
  std::deque<Out> queue;                ///< answers and data, in order
  std::optional<OpMessage> outstanding; ///< link-level: sent, 9997 not yet back
  TimeNs outstanding_at = 0;
  int outstanding_resends = 0;

  int result_revision = 0; ///< 0: not subscribed
  bool pset_subscribed = false;
  bool alarms_subscribed = false;
  // Application-level ack of the last 0061.
  std::optional<OpMessage> result_unacked;
  TimeNs result_sent_at = 0;
  int result_resends = 0;
  bool close_after_flush = false;
};

} // namespace

class OpServer final : public SimServer {
public:
  explicit OpServer(ToolSimulatorParams params)
      : params_(std::move(params))
      , endpoint_(toolctl::parse_endpoint(params_.listen, toolctl::EndpointUse::Listen))
      , log_(params_.log)
      , model_(params_, log_)
      , answer_delay_(from_ms(params_.answer_delay_ms))
      , result_ack_timeout_(from_ms(params_.result_ack_timeout_ms))
      , link_timeout_(static_cast<TimeNs>(params_.link_timeout_s * 1e9)) {
    if (::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0) {
      throw std::runtime_error(std::string("toolsim: pipe: ") + std::strerror(errno));
    }
    listen_on_bound_port(true);
  }

  ~OpServer() override {
    for (Client& c : clients_) {
      ::close(c.fd);
    }
    if (listen_fd_ != -1) {
      ::close(listen_fd_);
    }
    ::close(wake_[0]);
    ::close(wake_[1]);
  }

  void run() override {
    while (!stopping_.load()) {
      apply_down();
      if (want_drop_.exchange(false)) {
        std::lock_guard lock(mutex_);
        close_all("dropped by the simulator");
      }
      fd_set readable;
      FD_ZERO(&readable);
      int max_fd = wake_[0];
      FD_SET(wake_[0], &readable);
      if (listen_fd_ != -1) {
        FD_SET(listen_fd_, &readable);
        max_fd = std::max(max_fd, listen_fd_);
      }
      for (const Client& c : clients_) {
        if (c.fd != -1) {
          FD_SET(c.fd, &readable);
          max_fd = std::max(max_fd, c.fd);
        }
      }
      timeval timeout{0, kTickUs};
      const int n = ::select(max_fd + 1, &readable, nullptr, nullptr, &timeout);
      std::lock_guard lock(mutex_);
      const TimeNs now = steady_ns();
      if (n > 0) {
        if (FD_ISSET(wake_[0], &readable)) {
          char drain[64];
          while (::read(wake_[0], drain, sizeof drain) > 0) {
          }
        }
        if (listen_fd_ != -1 && FD_ISSET(listen_fd_, &readable)) {
          accept_client(now);
        }
        for (Client& c : clients_) {
          if (c.fd != -1 && FD_ISSET(c.fd, &readable)) {
            read_client(c, now);
          }
        }
      }
      tick(now);
      clients_.erase(std::remove_if(clients_.begin(), clients_.end(),
                                    [](const Client& c) { return c.fd == -1; }),
                     clients_.end());
      model_.set_clients(static_cast<int>(clients_.size()));
    }
  }

  void stop() override {
    stopping_.store(true);
    wake();
  }
  void set_down(bool down) override {
    want_down_.store(down);
    wake();
  }
  void drop_link() override {
    want_drop_.store(true);
    wake();
  }
  void silence_for(double ms) override {
    silent_until_.store(steady_ns() + static_cast<TimeNs>(ms * 1e6));
    log_.write("silence", ",\"ms\":" + std::to_string(ms));
  }
  void set_pset_offset(int offset) override {
    std::lock_guard lock(mutex_);
    pset_offset_ = offset;
  }
  void log_event(std::string_view event, std::string_view fields) override {
    log_.write(event, fields);
  }
  std::uint16_t port() const override { return port_; }
  const toolctl::Endpoint& endpoint() const override { return endpoint_; }
  bool attempt(bool ok) override {
    std::lock_guard lock(mutex_);
    return model_.attempt(ok, steady_ns());
  }
  void inject_fault(int code) override {
    std::lock_guard lock(mutex_);
    model_.inject_fault(code);
    toolctl::OpAlarm alarm;
    alarm.error_code = "E" + toolctl::op_digits(code % 1000, 3);
    alarm.tool_ready = false;
    alarm.time = timestamp_now();
    for (Client& c : clients_) {
      if (c.alarms_subscribed) {
        queue(c, toolctl::alarm(alarm), steady_ns());
      }
    }
  }
  ToolSimulatorState state() override {
    std::lock_guard lock(mutex_);
    ToolSimulatorState s = model_.state();
    s.results_sent = results_sent_;
    s.results_resent = results_resent_;
    s.sessions = sessions_;
    s.part_id = part_id_;
    s.first_command_mid = first_command_mid_;
    return s;
  }

private:
  void wake() {
    const char byte = 1;
    [[maybe_unused]] const auto written = ::write(wake_[1], &byte, 1);
  }

  void listen_on_bound_port(bool first) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE;
    addrinfo* found = nullptr;
    const std::string port = std::to_string(first ? endpoint_.port : port_);
    if (::getaddrinfo(endpoint_.host.c_str(), port.c_str(), &hints, &found) != 0 ||
        found == nullptr) {
      throw std::runtime_error("toolsim: cannot resolve " + endpoint_.text);
    }
    const ListenSocket bound =
        listen_tcp(found->ai_addr, static_cast<socklen_t>(found->ai_addrlen), 4);
    ::freeaddrinfo(found);
    if (bound.fd == -1) {
      if (first) {
        throw std::runtime_error("toolsim: listen on " + endpoint_.text + ": " + bound.error);
      }
      log_.write("error", ",\"what\":\"listen again on port " + port + ": " + bound.error + "\"");
      return;
    }
    port_ = bound.port;
    listen_fd_ = bound.fd;
  }

  void apply_down() {
    const bool down = want_down_.load();
    if (down == is_down_) {
      return;
    }
    std::lock_guard lock(mutex_);
    if (down) {
      close_all("off the network");
      ::close(listen_fd_);
      listen_fd_ = -1;
      is_down_ = true;
      return;
    }
    listen_on_bound_port(false);
    is_down_ = listen_fd_ == -1;
  }

  void close_all(const char* why) {
    for (Client& c : clients_) {
      close_client(c, why);
    }
  }

  void close_client(Client& c, const std::string& why) {
    if (c.fd == -1) {
      return;
    }
    ::close(c.fd);
    c.fd = -1;
    log_.write("op_closed", ",\"client\":" + std::to_string(c.id) + ",\"why\":\"" + why + "\"");
  }

  void accept_client(TimeNs now) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd == -1) {
      return;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    Client c;
    c.fd = fd;
    c.id = ++client_ids_;
    c.last_rx = now;
    clients_.push_back(std::move(c));
    log_.write("op_connected", ",\"client\":" + std::to_string(client_ids_));
  }

  void read_client(Client& c, TimeNs now) {
    std::array<char, 4096> buffer{};
    const ssize_t got = ::recv(c.fd, buffer.data(), buffer.size(), 0);
    if (got <= 0) {
      if (got == 0 || (errno != EAGAIN && errno != EINTR)) {
        close_client(c, "the client closed the connection");
      }
      return;
    }
    c.framer.feed(std::string_view(buffer.data(), static_cast<std::size_t>(got)));
    try {
      while (auto m = c.framer.next()) {
        c.last_rx = now;
        receive(c, *m, now);
        if (c.fd == -1) {
          return;
        }
      }
    } catch (const toolctl::OpFormatError& e) {
      close_client(c, std::string("framing: ") + e.what());
    }
  }

  /// Sends at once (link-level acks) or from the queue.
  void transmit(Client& c, OpMessage m) {
    const std::string bytes = toolctl::encode(m);
    if (::send(c.fd, bytes.data(), bytes.size(), MSG_NOSIGNAL) !=
        static_cast<ssize_t>(bytes.size())) {
      close_client(c, "send failed");
    }
  }

  void queue(Client& c, OpMessage m, TimeNs now, TimeNs delay = 0) {
    c.queue.push_back({std::move(m), now + delay});
  }

  void answer(Client& c, OpMessage m, TimeNs now) { queue(c, std::move(m), now, answer_delay_); }

  void receive(Client& c, const OpMessage& m, TimeNs now) {
    const int got = m.header.mid;
    if (silent_until_.load() > now) {
      // `silence MS`: the controller answers nothing, not even link-level acks.
      log_.write("op_rx_ignored",
                 ",\"client\":" + std::to_string(c.id) + ",\"mid\":" + std::to_string(got));
      return;
    }
    if (got == mid::kLinkAck) {
      on_link_ack(c, m);
      return;
    }
    if (got == mid::kLinkError) {
      close_client(c, "the client sent link error " + m.data);
      return;
    }
    if (c.link_level) {
      // Link level: check the number, ack at once (open-protocol.md, "Link level").
      const int seq = m.header.sequence;
      OpMessage reply;
      bool act = false;
      if (seq == c.rx_expected) {
        reply = op::link_ack(got);
        c.rx_last = seq;
        c.rx_last_mid = got;
        c.rx_expected = toolctl::next_sequence(seq);
        act = true;
      } else if (seq == c.rx_last && got == c.rx_last_mid) {
        reply = op::link_ack(got);
      } else {
        reply = op::link_error(got, toolctl::link_error::kSequence);
      }
      reply.header.sequence = toolctl::next_sequence(seq);
      transmit(c, reply);
      if (!act) {
        return;
      }
    }
    log_.write("op_rx", ",\"client\":" + std::to_string(c.id) + ",\"mid\":" + std::to_string(got) +
                            ",\"rev\":" + std::to_string(m.header.revision) +
                            ",\"seq\":" + std::to_string(m.header.sequence));
    if (c.started && !c.first_command_seen && got != mid::kCommStart) {
      c.first_command_seen = true;
      first_command_mid_ = got;
    }
    if (const auto e = params_.error_mids.find(got); e != params_.error_mids.end()) {
      answer(c, op::command_error(got, e->second), now);
      return;
    }
    switch (got) {
    case mid::kCommStart:
      return comm_start(c, m, now);
    case mid::kCommStop:
      answer(c, op::command_accepted(got), now);
      c.close_after_flush = true;
      return;
    case mid::kKeepAlive:
      if (!c.link_level) {
        answer(c, op::keep_alive(), now);
      }
      return;
    case mid::kResultAck:
      return on_result_ack(c);
    case mid::kPsetSelectedAck:
    case mid::kAlarmAck:
    case mid::kAlarmAcknowledgedAck:
    case mid::kAlarmStatusAck:
      return;
    default:
      break;
    }
    if (!c.started) {
      answer(c, op::command_error(got, toolctl::op_error::kInvalidData), now);
      return;
    }
    command(c, m, now);
  }

  void comm_start(Client& c, const OpMessage& m, TimeNs now) {
    const bool other = std::any_of(clients_.begin(), clients_.end(), [&](const Client& o) {
      return o.fd != -1 && o.id != c.id && o.started;
    });
    if (other) {
      answer(c, op::command_error(mid::kCommStart, toolctl::op_error::kClientAlreadyConnected),
             now);
      return;
    }
    if (m.header.revision > params_.max_comm_revision) {
      answer(c, op::command_error(mid::kCommStart, toolctl::op_error::kRevisionUnsupported), now);
      return;
    }
    const int revision = m.header.revision;
    answer(c, toolctl::comm_start_ack(revision, 1, 1, "fastrack toolsim", params_.sequence_numbers),
           now);
    c.started = true;
    c.first_command_seen = false;
    ++sessions_;
    // Numbering starts at 01 for both sides after 0001/0002 (from the next message on).
    c.pending_link_level = revision >= 6 && params_.sequence_numbers;
  }

  void command(Client& c, const OpMessage& m, TimeNs now) {
    const int got = m.header.mid;
    try {
      switch (got) {
      case mid::kDisableTool:
      case mid::kEnableTool:
        model_.set_enable(got == mid::kEnableTool, now);
        answer(c, op::command_accepted(got), now);
        return;
      case mid::kSelectPset: {
        const int pset = toolctl::parse_select_pset(m);
        const bool known = pset >= 1 && (params_.psets.empty() || params_.psets.count(pset) > 0);
        if (!known) {
          answer(c, op::command_error(got, toolctl::op_error::kPsetNotPresent), now);
          return;
        }
        const auto torque = params_.psets.empty() ? pset * 100 : params_.psets.at(pset);
        model_.select_pset(pset, torque, now);
        pset_active_ = pset;
        answer(c, op::command_accepted(got), now);
        if (c.pset_subscribed) {
          queue(c, op::pset_selected(pset + pset_offset_, timestamp_now()), now, answer_delay_);
        }
        return;
      }
      case mid::kVehicleId:
        part_id_ = toolctl::parse_vehicle_id(m);
        answer(c, op::command_accepted(got), now);
        return;
      case mid::kResultSubscribe:
        if (c.result_revision != 0) {
          answer(c, op::command_error(got, toolctl::op_error::kResultSubscriptionExists), now);
        } else if (m.header.revision > 2) {
          answer(c, op::command_error(got, toolctl::op_error::kRevisionUnsupported), now);
        } else {
          c.result_revision = m.header.revision;
          answer(c, op::command_accepted(got), now);
        }
        return;
      case mid::kResultUnsubscribe:
        answer(c, c.result_revision != 0 ? op::command_accepted(got) : op::command_error(got, 10),
               now);
        c.result_revision = 0;
        return;
      case mid::kPsetSubscribe:
        c.pset_subscribed = true;
        answer(c, op::command_accepted(got), now);
        queue(c, op::pset_selected(pset_active_ + pset_offset_, timestamp_now()), now,
              answer_delay_);
        return;
      case mid::kPsetUnsubscribe:
        c.pset_subscribed = false;
        answer(c, op::command_accepted(got), now);
        return;
      case mid::kAlarmSubscribe:
        c.alarms_subscribed = true;
        answer(c, op::command_accepted(got), now);
        return;
      case mid::kAlarmUnsubscribe:
        c.alarms_subscribed = false;
        answer(c, op::command_accepted(got), now);
        return;
      case mid::kOldResultRequest: {
        const std::int64_t id = toolctl::parse_old_result_request(m);
        const auto it = id == 0 ? (history_.empty() ? history_.end() : std::prev(history_.end()))
                                : history_.find(id);
        if (it == history_.end()) {
          answer(c, op::command_error(got, toolctl::op_error::kTighteningIdNotFound), now);
        } else {
          answer(c, toolctl::old_result_message(it->second), now);
        }
        return;
      }
      default:
        answer(c, op::command_error(got, toolctl::op_error::kUnknownMid), now);
        return;
      }
    } catch (const toolctl::OpFormatError&) {
      answer(c, op::command_error(got, toolctl::op_error::kInvalidData), now);
    }
  }

  void on_link_ack(Client& c, const OpMessage& m) {
    if (!c.outstanding ||
        m.header.sequence != toolctl::next_sequence(c.outstanding->header.sequence)) {
      return;
    }
    if (c.outstanding->header.mid == mid::kResult) {
      if (ignored_acks_ < params_.ignore_result_acks) {
        ++ignored_acks_;
        log_.write("op_ack_lost", ",\"client\":" + std::to_string(c.id) + ",\"mid\":9997");
        return;
      }
    }
    c.outstanding.reset();
  }

  void on_result_ack(Client& c) {
    if (!c.result_unacked) {
      return;
    }
    if (ignored_acks_ < params_.ignore_result_acks) {
      ++ignored_acks_;
      log_.write("op_ack_lost", ",\"client\":" + std::to_string(c.id) + ",\"mid\":62");
      return;
    }
    c.result_unacked.reset();
  }

  void tick(TimeNs now) {
    model_.tick(now);
    bool live = false;
    for (Client& c : clients_) {
      if (c.fd == -1) {
        continue;
      }
      if (now - c.last_rx >= link_timeout_) {
        close_client(c, "silent for " + std::to_string(params_.link_timeout_s) + " s");
        continue;
      }
      live = live || c.started;
      resend_result_if_due(c, now);
      flush(c, now);
    }
    if (live) {
      model_.feed_watchdog(now);
    }
    take_new_result(now);
  }

  void take_new_result(TimeNs now) {
    const ToolSimulatorState s = model_.state();
    if (s.result_seq == last_result_seq_) {
      return;
    }
    last_result_seq_ = s.result_seq;
    const RundownRecord r = model_.last_rundown();
    // The model waits for RESULT_ACK before the next rundown; an Open Protocol controller keeps
    // results of its own and goes on, whatever its integrator does.
    model_.acknowledge_result(now);
    toolctl::OpTightening t;
    t.cell_id = 1;
    t.channel_id = 1;
    t.controller_name = "fastrack toolsim";
    t.vin = part_id_;
    t.pset = r.pset;
    t.batch_size = 1;
    t.batch_counter = 1;
    t.ok = r.ok;
    t.torque_status = r.ok ? 1 : 0;
    t.angle_status = 1;
    t.batch_status = r.ok ? 1 : 0;
    t.torque_target_cnm = r.torque_target_cnm;
    t.torque_min_cnm = r.torque_target_cnm * 95 / 100;
    t.torque_max_cnm = r.torque_target_cnm * 105 / 100;
    t.torque_cnm = r.final_torque_cnm;
    t.angle_min_deg = 30;
    t.angle_max_deg = 90;
    t.angle_target_deg = 45;
    t.angle_deg = r.final_angle_ddeg / 10;
    t.timestamp = timestamp_now();
    t.pset_changed = t.timestamp;
    t.tightening_id = s.result_seq;
    history_[t.tightening_id] = t;
    for (Client& c : clients_) {
      if (c.fd != -1 && c.started && c.result_revision != 0) {
        OpMessage m = toolctl::result_message(t, c.result_revision);
        ++results_sent_;
        log_.write("op_result", ",\"client\":" + std::to_string(c.id) +
                                    ",\"tightening_id\":" + std::to_string(t.tightening_id) +
                                    ",\"ok\":" + (t.ok ? "true" : "false"));
        if (!c.link_level) {
          c.result_unacked = m;
          c.result_sent_at = now;
          c.result_resends = 0;
        }
        queue(c, std::move(m), now);
      }
    }
  }

  /// Application level: a 0061 without its 0062 is sent again, then the link is dropped.
  void resend_result_if_due(Client& c, TimeNs now) {
    if (!c.result_unacked || now - c.result_sent_at < result_ack_timeout_) {
      return;
    }
    if (c.result_resends >= params_.result_resends) {
      close_client(c, "0061 not acknowledged after " + std::to_string(c.result_resends) +
                          " resend(s)");
      return;
    }
    ++c.result_resends;
    ++results_resent_;
    c.result_sent_at = now;
    log_.write("op_result_resent", ",\"client\":" + std::to_string(c.id));
    queue(c, *c.result_unacked, now);
  }

  void flush(Client& c, TimeNs now) {
    if (c.link_level && c.outstanding) {
      if (now - c.outstanding_at < result_ack_timeout_) {
        return;
      }
      if (c.outstanding_resends >= params_.result_resends) {
        close_client(c, "MID " + std::to_string(c.outstanding->header.mid) +
                            " not link-acknowledged after " +
                            std::to_string(c.outstanding_resends) + " resend(s)");
        return;
      }
      ++c.outstanding_resends;
      if (c.outstanding->header.mid == mid::kResult) {
        ++results_resent_;
        log_.write("op_result_resent", ",\"client\":" + std::to_string(c.id));
      }
      c.outstanding_at = now;
      transmit(c, *c.outstanding); // the same sequence number: a repeat
      return;
    }
    while (!c.queue.empty() && c.queue.front().due <= now && c.fd != -1) {
      OpMessage m = std::move(c.queue.front().message);
      c.queue.pop_front();
      if (c.link_level && m.header.mid != mid::kLinkAck) {
        c.tx_sequence = toolctl::next_sequence(c.tx_sequence);
        m.header.sequence = c.tx_sequence;
        c.outstanding = m;
        c.outstanding_at = now;
        c.outstanding_resends = 0;
        transmit(c, m);
        return; // one outstanding message at a time
      }
      transmit(c, m);
      if (m.header.mid == mid::kCommStartAck && c.pending_link_level) {
        c.link_level = true;
        c.tx_sequence = 0;
        c.rx_expected = 1;
        c.rx_last = 0;
        c.rx_last_mid = 0;
      }
    }
    if (c.close_after_flush && c.queue.empty() && !c.outstanding) {
      close_client(c, "MID 0003 communication stop");
    }
  }

  ToolSimulatorParams params_;
  toolctl::Endpoint endpoint_;
  RundownLog log_;
  std::mutex mutex_;
  ToolModel model_;
  TimeNs answer_delay_;
  TimeNs result_ack_timeout_;
  TimeNs link_timeout_;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::vector<Client> clients_;
  int client_ids_ = 0;
  int wake_[2] = {-1, -1};
  std::atomic<bool> stopping_{false};
  std::atomic<bool> want_down_{false};
  std::atomic<bool> want_drop_{false};
  bool is_down_ = false;

  int pset_active_ = 0;
  int pset_offset_ = 0;                 ///< 0015 reports the selected Pset + this (a mismatch)
  std::atomic<TimeNs> silent_until_{0}; ///< `silence MS`: nothing is answered before this
  std::string part_id_;
  std::uint32_t last_result_seq_ = 0;
  std::map<std::int64_t, toolctl::OpTightening> history_;
  int ignored_acks_ = 0;
  int results_sent_ = 0;
  int results_resent_ = 0;
  int sessions_ = 0;
  int first_command_mid_ = 0;
};

std::unique_ptr<SimServer> make_open_protocol_server(ToolSimulatorParams params) {
  return std::make_unique<OpServer>(std::move(params));
}

} // namespace fastrack::toolsim
