#include <fastrack/core/host_clock.hpp>
#include <fastrack/gx2/gx2_driver.hpp>
#include <fastrack/gx2/serial_line.hpp>

#include <boost/asio/write.hpp>
#include <boost/system/system_error.hpp>

#include <algorithm>
#include <memory>
#include <sstream>
#include <unistd.h>

namespace fastrack::gx2 {
namespace {

std::string trim_right(std::string text) {
  while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) {
    text.pop_back();
  }
  return text;
}

} // namespace

const char* to_string(Gx2EventKind kind) {
  switch (kind) {
  case Gx2EventKind::Connected:
    return "connected";
  case Gx2EventKind::Identified:
    return "identified";
  case Gx2EventKind::Streaming:
    return "streaming";
  case Gx2EventKind::Lost:
    return "lost";
  case Gx2EventKind::OpenFailed:
    return "open failed";
  case Gx2EventKind::StartupFailed:
    return "start-up failed";
  }
  return "?";
}

Gx2Driver::Gx2Driver(boost::asio::io_context& io, Gx2DriverParams params, Gx2Handlers handlers)
    : params_(std::move(params))
    , handlers_(std::move(handlers))
    , port_(io)
    , phase_timer_(io)
    , silence_timer_(io)
    , reconnect_timer_(io)
    , backoff_(params_.backoff_initial)
    , clock_(wire_time_ns(reply_length(params_.packet), params_.baud)) {
  if (params_.packet != AccelRateMag && params_.packet != AccelRate) {
    throw std::invalid_argument("gx2: streamed packet must be 0xCB or 0xC2");
  }
}

Gx2Driver::~Gx2Driver() {
  stop();
  // Completions still queued in the io_context check this token and do nothing.
  life_.reset();
}

void Gx2Driver::start() {
  if (!stopped_) {
    return;
  }
  stopped_ = false;
  backoff_ = params_.backoff_initial;
  open_port();
}

void Gx2Driver::stop() {
  if (stopped_) {
    return;
  }
  stopped_ = true;
  if (phase_ == Phase::Streaming && port_.is_open()) {
    // Best effort, non-blocking (Asio keeps the descriptor in non-blocking mode):
    // leave the device quiet for the next host.
    const std::uint8_t fa = StopContinuous;
    [[maybe_unused]] const auto n = ::write(port_.native_handle(), &fa, 1);
  }
  close_port();
  reconnect_timer_.cancel();
}

template <class F>
auto Gx2Driver::guarded(F&& f) {
  return [alive = std::weak_ptr<int>(life_), gen = generation_, this,
          f = std::forward<F>(f)](auto&&... args) mutable {
    if (alive.expired() || gen != generation_) {
      return; // the port this completion belongs to is gone
    }
    f(std::forward<decltype(args)>(args)...);
  };
}

void Gx2Driver::open_port() {
  if (stopped_) {
    return;
  }
  boost::system::error_code ec;
  port_.open(params_.port, ec);
  if (ec) {
    emit(Gx2EventKind::OpenFailed, params_.port + ": " + ec.message());
    schedule_reconnect();
    return;
  }
  try {
    configure_serial_line(port_, params_.port, params_.baud);
  } catch (const boost::system::system_error& e) {
    emit(Gx2EventKind::OpenFailed, e.what());
    close_port();
    schedule_reconnect();
    return;
  }
  try_low_latency(port_); // optional: ENOTTY on a pty
  ++counters_.connects;
  emit(Gx2EventKind::Connected, params_.port);
  attempt_ = 0;
  read_more();
  begin_startup();
}

void Gx2Driver::close_port() {
  ++generation_;
  boost::system::error_code ec;
  if (port_.is_open()) {
    port_.close(ec);
  }
  phase_timer_.cancel();
  silence_timer_.cancel();
  tx_queue_.clear();
  writing_ = false;
  enter(Phase::Closed);
}

void Gx2Driver::schedule_reconnect() {
  if (stopped_) {
    return;
  }
  reconnect_timer_.expires_after(backoff_);
  reconnect_timer_.async_wait(
      [alive = std::weak_ptr<int>(life_), this](const boost::system::error_code& ec) {
        if (!ec && !alive.expired()) {
          open_port();
        }
      });
  backoff_ = std::min(backoff_ * 2, params_.backoff_max);
}

void Gx2Driver::lose(const std::string& cause) {
  ++counters_.losses;
  close_port();
  emit(Gx2EventKind::Lost, cause);
  schedule_reconnect();
}

void Gx2Driver::enter(Phase phase) {
  phase_ = phase;
  ++phase_token_;
}

void Gx2Driver::arm_phase_timer(std::chrono::milliseconds delay, void (Gx2Driver::*next)()) {
  phase_timer_.expires_after(delay);
  phase_timer_.async_wait(
      guarded([this, token = phase_token_, next](const boost::system::error_code& ec) {
        if (!ec && token == phase_token_) {
          (this->*next)();
        }
      }));
}

// wire.md §1 host start-up: FA, wait, flush input, identify, C4 C1 29 cc, check the echo.
void Gx2Driver::begin_startup() {
  if (attempt_ >= params_.startup_attempts) {
    emit(Gx2EventKind::StartupFailed, params_.port + ": no valid answer after " +
                                          std::to_string(attempt_) + " start-up attempts");
    lose("start-up failed");
    return;
  }
  ++attempt_;
  const std::array<std::uint8_t, 1> fa{StopContinuous};
  send(fa);
  enter(Phase::Settling);
  arm_phase_timer(params_.settle, &Gx2Driver::after_settle);
}

void Gx2Driver::after_settle() {
  flush_input(port_);
  parser_.clear();
  if (params_.identify) {
    const std::array<std::uint8_t, 1> e9{FirmwareVersion};
    send(e9);
    enter(Phase::AwaitFirmware);
    arm_phase_timer(params_.reply_timeout, &Gx2Driver::begin_startup);
  } else {
    request_stream();
  }
}

void Gx2Driver::request_stream() {
  send(encode_continuous_request(params_.packet));
  enter(Phase::AwaitEcho);
  arm_phase_timer(params_.reply_timeout, &Gx2Driver::begin_startup);
}

void Gx2Driver::read_more() {
  port_.async_read_some(boost::asio::buffer(rx_),
                        guarded([this](const boost::system::error_code& ec, std::size_t n) {
                          if (ec) {
                            // EOF / EIO / ENXIO: unplugged adapter or closed pty master.
                            lose(params_.port + ": " + ec.message());
                            return;
                          }
                          const auto gen = generation_;
                          on_bytes(n);
                          if (gen == generation_ && !stopped_) {
                            read_more();
                          }
                        }));
}

void Gx2Driver::on_bytes(std::size_t n) {
  const TimeNs arrival = host_clock::now();
  const std::span<const std::uint8_t> chunk(rx_.data(), n);
  counters_.bytes_received += n;
  if (handlers_.on_rx_bytes) {
    handlers_.on_rx_bytes(arrival, chunk);
  }
  if (phase_ == Phase::Settling) {
    return; // what arrives before the flush is the old stream; the flush drops the rest
  }
  const auto gen = generation_;
  parser_.feed(chunk, [&](const Gx2Reply& reply) {
    if (gen == generation_) {
      on_reply(reply, arrival);
    }
  });
  counters_.parser = parser_.counters();
}

void Gx2Driver::on_reply(const Gx2Reply& reply, TimeNs arrival) {
  switch (phase_) {
  case Phase::AwaitFirmware:
    if (const auto version = decode_firmware_version(reply.bytes)) {
      firmware_ = *version;
      send(encode_device_identifier_request(2)); // model name
      enter(Phase::AwaitModel);
      arm_phase_timer(params_.reply_timeout, &Gx2Driver::begin_startup);
    }
    break;
  case Phase::AwaitModel:
    if (const auto id = decode_device_identifier(reply.bytes); id && id->selector == 2) {
      std::ostringstream detail;
      detail << "firmware " << firmware_ << ", model " << trim_right(id->text);
      emit(Gx2EventKind::Identified, detail.str());
      request_stream();
    }
    break;
  case Phase::AwaitEcho:
    if (const auto echo = decode_continuous_echo(reply.bytes)) {
      if (echo->command != params_.packet) {
        begin_startup(); // the device streams something else: start over
        return;
      }
      enter(Phase::Streaming);
      phase_timer_.cancel();
      attempt_ = 0;
      backoff_ = params_.backoff_initial;
      // A re-plugged device may have been power-cycled: new timer epoch, new offset.
      unwrapper_.reset();
      clock_.reset();
      last_sample_arrival_ = arrival;
      emit(Gx2EventKind::Streaming,
           "0x" + std::string(params_.packet == AccelRateMag ? "CB" : "C2"));
      arm_silence_watch();
    }
    break;
  case Phase::Streaming:
    if (reply.command == params_.packet) {
      on_inertial(reply.bytes, arrival);
    }
    break;
  case Phase::Closed:
  case Phase::Settling:
    break;
  }
}

void Gx2Driver::on_inertial(std::span<const std::uint8_t> bytes, TimeNs arrival) {
  const auto sample = decode_sample(bytes);
  if (!sample) {
    return;
  }
  const std::uint64_t ticks = unwrapper_.unwrap(sample->timer);
  const TimeNs t = clock_.map(ticks, arrival);
  last_sample_arrival_ = arrival;
  const ImuSample out = to_imu_sample(*sample, ticks, t, arrival, counters_.samples);
  ++counters_.samples;
  if (handlers_.on_sample) {
    handlers_.on_sample(out);
  }
}

void Gx2Driver::arm_silence_watch() {
  silence_timer_.expires_after(params_.silence_timeout);
  silence_timer_.async_wait(guarded([this](const boost::system::error_code& ec) {
    if (ec || phase_ != Phase::Streaming) {
      return;
    }
    const auto limit =
        std::chrono::duration_cast<std::chrono::nanoseconds>(params_.silence_timeout);
    // A transport timeout, like the timer that runs it: in real time even when a replay
    // scales the host clock (the interlock's IMU staleness limit is the session-time one).
    if (host_clock::to_real(host_clock::now() - last_sample_arrival_) >= limit) {
      lose(params_.port + ": no sample for " + std::to_string(params_.silence_timeout.count()) +
           " ms");
      return;
    }
    arm_silence_watch();
  }));
}

void Gx2Driver::send(std::span<const std::uint8_t> bytes) {
  if (handlers_.on_tx_bytes) {
    handlers_.on_tx_bytes(host_clock::now(), bytes);
  }
  tx_queue_.emplace_back(bytes.begin(), bytes.end());
  if (!writing_) {
    write_next();
  }
}

void Gx2Driver::write_next() {
  if (tx_queue_.empty()) {
    writing_ = false;
    return;
  }
  writing_ = true;
  boost::asio::async_write(port_, boost::asio::buffer(tx_queue_.front()),
                           guarded([this](const boost::system::error_code& ec, std::size_t) {
                             if (ec) {
                               lose(params_.port + ": write: " + ec.message());
                               return;
                             }
                             tx_queue_.pop_front();
                             write_next();
                           }));
}

void Gx2Driver::emit(Gx2EventKind kind, std::string detail) {
  if (handlers_.on_event) {
    handlers_.on_event(Gx2Event{kind, host_clock::now(), std::move(detail)});
  }
}

} // namespace fastrack::gx2
