// The transport-independent core of a CAN endpoint: one message = one struct can_frame.
#include <fastrack/balancer/can_endpoint.hpp>
#include <fastrack/core/host_clock.hpp>

#include <boost/asio/error.hpp>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <sys/socket.h>

namespace fastrack::balancer {
namespace {

// A full send queue drops frames instead of growing: a CAN controller with full
// mailboxes does the same, and a stalled peer must not exhaust memory.
constexpr std::size_t kMaxQueuedFrames = 4096;

} // namespace

CanEndpoint::CanEndpoint(boost::asio::io_context& io, std::string name, CanTransport transport)
    : name_(std::move(name))
    , socket_(io, transport.fd)
    , kernel_filter_(transport.kernel_filter) {}

CanEndpoint::~CanEndpoint() {
  close();
  life_.reset();
}

void CanEndpoint::set_filters(std::vector<CanFilter> filters) {
  filters_ = std::move(filters);
  if (kernel_filter_ != nullptr && socket_.is_open()) {
    kernel_filter_(socket_.native_handle(), filters_, name_);
  }
}

bool CanEndpoint::accepts(const CanFrame& frame) const {
  if (frame.error || frame.extended || frame.rtr) {
    return false; // the kernel filters' CAN_EFF_FLAG | CAN_RTR_FLAG mask, and no error mask
  }
  if (filters_.empty()) {
    return true;
  }
  for (const CanFilter& f : filters_) {
    if ((frame.id & f.mask) == (f.id & f.mask)) {
      return true;
    }
  }
  return false;
}

void CanEndpoint::start(FrameHandler on_frame, ErrorHandler on_error) {
  on_frame_ = std::move(on_frame);
  on_error_ = std::move(on_error);
  read_more();
}

void CanEndpoint::read_more() {
  socket_.async_read_some(
      boost::asio::buffer(rx_), [this, alive = std::weak_ptr<int>(life_)](
                                    const boost::system::error_code& ec, std::size_t n) {
        if (alive.expired() || !socket_.is_open()) {
          return;
        }
        if (ec) {
          // EOF: the bus server went away (seqpacket peer closed); ENETDOWN: iface down.
          fail(name_ + ": " + (ec == boost::asio::error::eof ? "bus closed" : ec.message()));
          return;
        }
        // This message, then any others already waiting (one wake-up per burst).
        for (;;) {
          deliver(n, host_clock::now());
          if (alive.expired() || !socket_.is_open()) {
            return;
          }
          const auto more = ::recv(socket_.native_handle(), rx_.data(), rx_.size(), MSG_DONTWAIT);
          if (more <= 0) {
            break; // EAGAIN, or EOF / error: the next read reports it
          }
          n = static_cast<std::size_t>(more);
        }
        if (!alive.expired() && socket_.is_open()) {
          read_more();
        }
      });
}

void CanEndpoint::deliver(std::size_t n, TimeNs arrival) {
  if (n != protocol::kLinuxCanFrameSize) {
    ++counters_.malformed;
    return;
  }
  std::array<std::uint8_t, protocol::kLinuxCanFrameSize> raw{};
  std::copy_n(rx_.begin(), raw.size(), raw.begin());
  const CanFrame frame = protocol::from_linux_bytes(raw);
  if (kernel_filter_ == nullptr && !accepts(frame)) {
    ++counters_.filtered;
    return;
  }
  ++counters_.received;
  if (on_frame_) {
    on_frame_(arrival, frame);
  }
}

void CanEndpoint::send(const CanFrame& frame) {
  if (!socket_.is_open()) {
    ++counters_.tx_dropped;
    return;
  }
  if (tx_.size() >= kMaxQueuedFrames) {
    ++counters_.tx_dropped;
    return;
  }
  tx_.push_back(protocol::to_linux_bytes(frame));
  if (!writing_) {
    write_next();
  }
}

// Writes what the socket takes now (non-blocking send, one message per frame), then
// waits for room: a burst costs one wake-up, not one per frame.
void CanEndpoint::write_next() {
  while (!tx_.empty()) {
    // MSG_NOSIGNAL: a bus server that went away is an error to report, not SIGPIPE.
    const auto n = ::send(socket_.native_handle(), tx_.front().data(), tx_.front().size(),
                          MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
      break;
    }
    if (n < 0) {
      fail(name_ + ": send: " + std::strerror(errno));
      return;
    }
    ++counters_.sent;
    tx_.pop_front();
  }
  if (tx_.empty()) {
    writing_ = false;
    return;
  }
  writing_ = true;
  socket_.async_wait(
      boost::asio::posix::stream_descriptor::wait_write,
      [this, alive = std::weak_ptr<int>(life_)](const boost::system::error_code& ec) {
        if (alive.expired() || !socket_.is_open()) {
          return;
        }
        if (ec) {
          fail(name_ + ": send: " + ec.message());
          return;
        }
        write_next();
      });
}

void CanEndpoint::fail(const std::string& cause) {
  close();
  if (on_error_) {
    auto handler = std::move(on_error_);
    on_error_ = nullptr;
    handler(cause);
  }
}

void CanEndpoint::close() {
  boost::system::error_code ec;
  if (socket_.is_open()) {
    socket_.close(ec);
  }
  tx_.clear();
  writing_ = false;
}

std::unique_ptr<CanEndpoint> open_can_endpoint(boost::asio::io_context& io, std::string_view spec) {
  // The backend table: scheme -> transport opener (one file each).
  struct Backend {
    std::string_view scheme;
    CanTransport (*open)(std::string_view);
  };
  static constexpr Backend kBackends[] = {
      {"socketcan:", &open_socketcan},
      {"unix:", &open_unix_seqpacket},
  };
  for (const Backend& backend : kBackends) {
    if (spec.substr(0, backend.scheme.size()) == backend.scheme) {
      const std::string_view rest = spec.substr(backend.scheme.size());
      if (rest.empty()) {
        throw CanEndpointError("CAN endpoint \"" + std::string(spec) + "\": nothing after '" +
                               std::string(backend.scheme) + "'");
      }
      return std::make_unique<CanEndpoint>(io, std::string(spec), backend.open(rest));
    }
  }
  throw CanEndpointError("CAN endpoint \"" + std::string(spec) +
                         "\": expected socketcan:IFACE or unix:PATH");
}

} // namespace fastrack::balancer
