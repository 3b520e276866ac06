// The simulator's server loop: one select() over the listening socket, the clients (TCP) or
// the serial line (RTU), and a wake-up pipe; every request is answered from the model's
// mapping under one mutex, so trigger_attempt() may come from any thread.
#include "listen_socket.hpp"
#include "sim_server.hpp"
#include "tool_model.hpp"

#include <fastrack/toolctl/endpoint.hpp>
#include <fastrack/toolctl/modbus_context.hpp>
#include <fastrack/toolsim/tool_simulator.hpp>

#include <modbus/modbus-tcp.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <mutex>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sstream>
#include <stdexcept>
#include <sys/select.h>
#include <sys/socket.h>
#include <thread>
#include <unistd.h>

namespace fastrack::toolsim {

namespace {
TimeNs steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
constexpr double kTickUs = 10000.0; // timers (watchdog, rundown end) resolve to 10 ms
} // namespace

class ModbusServer final : public SimServer {
public:
  explicit ModbusServer(ToolSimulatorParams params)
      : params_(std::move(params))
      , endpoint_(toolctl::parse_endpoint(params_.listen, toolctl::EndpointUse::Listen))
      , log_(params_.log)
      , model_(params_, log_)
      , ctx_(toolctl::new_modbus_context(endpoint_)) {
    if (!(params_.time_scale > 0.0 && params_.time_scale <= 1000.0)) {
      throw std::runtime_error("toolsim: time_scale must be in (0, 1000]");
    }
    if (::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0) {
      throw std::runtime_error(std::string("toolsim: pipe: ") + std::strerror(errno));
    }
    modbus_set_slave(ctx_.get(), endpoint_.unit.value_or(params_.map.unit));
    if (endpoint_.transport == toolctl::Transport::Tcp) {
      listen_fd_ = modbus_tcp_pi_listen(ctx_.get(), params_.max_clients);
      if (listen_fd_ == -1) {
        throw std::runtime_error("toolsim: listen on " + endpoint_.text + ": " +
                                 modbus_strerror(errno));
      }
      listen_ = bound_address(listen_fd_);
    } else if (modbus_connect(ctx_.get()) == -1) {
      throw std::runtime_error("toolsim: open " + endpoint_.device + ": " + modbus_strerror(errno));
    }
  }

  ~ModbusServer() override {
    for (int fd : clients_) {
      ::close(fd);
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
        for (int fd : clients_) {
          ::close(fd);
        }
        clients_.clear();
        std::lock_guard lock(mutex_);
        model_.set_clients(0);
      }
      fd_set readable;
      FD_ZERO(&readable);
      int max_fd = wake_[0];
      FD_SET(wake_[0], &readable);
      const int line = endpoint_.transport == toolctl::Transport::Tcp
                           ? listen_fd_
                           : modbus_get_socket(ctx_.get());
      if (line != -1) {
        FD_SET(line, &readable);
        max_fd = std::max(max_fd, line);
      }
      for (int fd : clients_) {
        FD_SET(fd, &readable);
        max_fd = std::max(max_fd, fd);
      }
      // 10 ms of session time between ticks, whatever the speed.
      timeval timeout{0, std::max(1000L, static_cast<long>(kTickUs / params_.time_scale))};
      const int n = ::select(max_fd + 1, &readable, nullptr, nullptr, &timeout);
      {
        std::lock_guard lock(mutex_);
        model_.tick(session_ns());
      }
      if (n <= 0) {
        continue;
      }
      if (FD_ISSET(wake_[0], &readable)) {
        char drain[64];
        while (::read(wake_[0], drain, sizeof drain) > 0) {
        }
      }
      if (endpoint_.transport == toolctl::Transport::Rtu) {
        if (FD_ISSET(line, &readable)) {
          serve_one();
        }
        continue;
      }
      if (listen_fd_ != -1 && FD_ISSET(listen_fd_, &readable)) {
        accept_client();
      }
      for (auto it = clients_.begin(); it != clients_.end();) {
        if (FD_ISSET(*it, &readable)) {
          modbus_set_socket(ctx_.get(), *it);
          if (!serve_one()) {
            ::close(*it);
            it = clients_.erase(it);
            std::lock_guard lock(mutex_);
            model_.set_clients(static_cast<int>(clients_.size()));
            continue;
          }
        }
        ++it;
      }
    }
  }

  void stop() override {
    stopping_.store(true);
    wake();
  }

  void set_down(bool down) override {
    if (endpoint_.transport != toolctl::Transport::Tcp) {
      throw std::logic_error("toolsim: only a tcp:// controller can go off the network");
    }
    want_down_.store(down);
    wake();
  }

  void log_event(std::string_view event, std::string_view fields) override {
    log_.write(event, fields);
  }

  void drop_link() override {
    want_drop_.store(true);
    wake();
  }
  void silence_for(double ms) override {
    silent_until_.store(session_ns() + static_cast<TimeNs>(ms * 1e6));
    log_.write("silence", ",\"ms\":" + std::to_string(ms));
  }
  void set_pset_offset(int offset) override {
    std::lock_guard lock(mutex_);
    model_.set_pset_offset(offset);
  }

  std::uint16_t port() const override { return listen_.port; }
  const toolctl::Endpoint& endpoint() const override { return endpoint_; }

  bool attempt(bool ok) override {
    std::lock_guard lock(mutex_);
    return model_.attempt(ok, session_ns());
  }
  void inject_fault(int code) override {
    std::lock_guard lock(mutex_);
    model_.inject_fault(code);
  }
  ToolSimulatorState state() override {
    std::lock_guard lock(mutex_);
    return model_.state();
  }

private:
  /// The controller's own clock: steady time × time_scale (session time in a replay).
  TimeNs session_ns() const {
    return static_cast<TimeNs>(static_cast<double>(steady_ns()) * params_.time_scale);
  }

  void wake() {
    const char byte = 1;
    [[maybe_unused]] const auto written = ::write(wake_[1], &byte, 1);
  }

  // On the server's thread: off the network (listening socket and connections closed,
  // as a controller that is switched off), or back on the port it had.
  void apply_down() {
    const bool down = want_down_.load();
    if (down == is_down_) {
      return;
    }
    is_down_ = down;
    if (down) {
      for (int fd : clients_) {
        ::close(fd);
      }
      clients_.clear();
      ::close(listen_fd_);
      listen_fd_ = -1;
      std::lock_guard lock(mutex_);
      model_.set_clients(0);
      return;
    }
    const ListenSocket again = listen_tcp(reinterpret_cast<const sockaddr*>(&listen_.address),
                                          listen_.address_length, params_.max_clients);
    listen_fd_ = again.fd;
    if (listen_fd_ == -1) {
      log_.write("error", ",\"what\":\"listen again on port " + std::to_string(listen_.port) +
                              ": " + again.error + "\"");
      is_down_ = true; // try again on the next turn of the loop
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  void accept_client() {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd == -1) {
      return;
    }
    if (static_cast<int>(clients_.size()) >= params_.max_clients) {
      ::close(fd); // more clients than the controller serves: refuse like a full device
      return;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    clients_.push_back(fd);
    std::lock_guard lock(mutex_);
    model_.set_clients(static_cast<int>(clients_.size()));
  }

  /// Receives and answers one request; false if the connection is gone.
  bool serve_one() {
    std::uint8_t request[MODBUS_MAX_ADU_LENGTH];
    const int length = modbus_receive(ctx_.get(), request);
    if (length == 0) {
      return true; // RTU: a request for another unit
    }
    if (length == -1) {
      if (endpoint_.transport == toolctl::Transport::Rtu) {
        modbus_flush(ctx_.get()); // a bad frame on the line: drop it, keep serving
        if (errno == EIO) {
          std::this_thread::sleep_for(std::chrono::milliseconds(50)); // line hung up
        }
        return true;
      }
      return false;
    }
    if (silent_until_.load() > session_ns()) {
      return true; // read and dropped: the client times out
    }
    std::lock_guard lock(mutex_);
    const TimeNs now = session_ns();
    model_.tick(now);
    const unsigned exception = model_.check_request(request, modbus_get_header_length(ctx_.get()));
    if (exception != 0) {
      modbus_reply_exception(ctx_.get(), request, exception);
      return true;
    }
    modbus_reply(ctx_.get(), request, length, model_.mapping());
    model_.after_request(now);
    return true;
  }

  ToolSimulatorParams params_;
  toolctl::Endpoint endpoint_;
  RundownLog log_;
  std::mutex mutex_;
  ToolModel model_;
  toolctl::ModbusContext ctx_;
  int listen_fd_ = -1;
  ListenSocket listen_; ///< where the first socket listened: the port to listen on again
  std::atomic<bool> want_down_{false};
  std::atomic<bool> want_drop_{false};
  bool is_down_ = false; ///< the server thread's view of want_down_
  std::vector<int> clients_;
  int wake_[2] = {-1, -1};
  std::atomic<bool> stopping_{false};
  std::atomic<TimeNs> silent_until_{0};
};

std::map<int, std::int32_t> psets_from_station(const config::Station& station) {
  std::map<int, std::int32_t> psets;
  for (const auto& bolt : station.bolts) {
    const auto torque = static_cast<std::int32_t>(std::lround(bolt.torque_nm * 100.0));
    const auto [it, added] = psets.emplace(bolt.pset, torque);
    if (!added && it->second != torque) {
      throw std::invalid_argument("toolsim: Pset " + std::to_string(bolt.pset) + " of bolt " +
                                  bolt.id + " holds " + std::to_string(torque) +
                                  " cN·m, another bolt gives it " + std::to_string(it->second));
    }
  }
  return psets;
}

std::unique_ptr<SimServer> make_modbus_server(ToolSimulatorParams params) {
  return std::make_unique<ModbusServer>(std::move(params));
}

namespace {
std::unique_ptr<SimServer> make_server(ToolSimulatorParams params) {
  const auto endpoint = toolctl::parse_endpoint(params.listen, toolctl::EndpointUse::Listen);
  return endpoint.transport == toolctl::Transport::OpenProtocol
             ? make_open_protocol_server(std::move(params))
             : make_modbus_server(std::move(params));
}
} // namespace

ToolSimulator::ToolSimulator(ToolSimulatorParams params)
    : server_(make_server(std::move(params))) {}

ToolSimulator::~ToolSimulator() {
  stop();
}

void ToolSimulator::start() {
  if (!thread_.joinable()) {
    thread_ = std::thread([this] { server_->run(); });
  }
}

void ToolSimulator::run() {
  server_->run();
}

void ToolSimulator::stop() {
  server_->stop();
  if (thread_.joinable()) {
    thread_.join();
  }
}

std::uint16_t ToolSimulator::port() const {
  return server_->port();
}

std::string ToolSimulator::client_endpoint() const {
  const toolctl::Endpoint& e = server_->endpoint();
  if (e.transport == toolctl::Transport::Rtu) {
    return toolctl::to_string(e);
  }
  // (openprotocol:// and tcp:// both dial the bound port)
  toolctl::Endpoint dial = e;
  dial.port = port();
  return toolctl::to_string(dial);
}

bool ToolSimulator::trigger_attempt(bool ok) {
  return server_->attempt(ok);
}
void ToolSimulator::inject_fault(int error_code) {
  server_->inject_fault(error_code);
}
ToolSimulatorState ToolSimulator::state() const {
  return server_->state();
}
void ToolSimulator::set_down(bool down) {
  server_->set_down(down);
}
void ToolSimulator::silence_for(double ms) {
  server_->silence_for(ms);
}
void ToolSimulator::set_pset_offset(int offset) {
  server_->set_pset_offset(offset);
}
void ToolSimulator::log_event(std::string_view event, std::string_view fields) {
  server_->log_event(event, fields);
}
void ToolSimulator::drop_link() {
  server_->drop_link();
}

} // namespace fastrack::toolsim
