// A CAN bus endpoint, whatever carries it (wire.md §2 "CAN endpoints"):
//   socketcan:IFACE  a PF_CAN raw socket bound to the interface (production);
//   unix:PATH        an AF_UNIX SOCK_SEQPACKET socket connected to PATH, one 16-byte
//                    struct can_frame per message (tests, replay, `fastrack vcan`).
// One core does the reading, writing and filtering over the socket each transport
// opens (libmodbus' shape: the protocol code above never asks which transport).
#pragma once

#include <fastrack/core/time.hpp>
#include <fastrack/protocol/can_frame.hpp>

#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace fastrack::balancer {

using protocol::CanFrame;

/// Accepts a standard (11-bit) data frame when (frame.id & mask) == (id & mask); like
/// SocketCAN's struct can_filter with CAN_EFF_FLAG and CAN_RTR_FLAG in the mask.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0x7FF;
};

/// An endpoint that cannot be opened: what() names the endpoint and the cause.
class CanEndpointError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// What each transport provides to the core (one file per transport).
struct CanTransport {
  int fd = -1; ///< connected / bound socket, owned by the endpoint from now on
  /// Installs the filters in the kernel; null when the transport filters in user space.
  void (*kernel_filter)(int fd, std::span<const CanFilter> filters,
                        const std::string& name) = nullptr;
};

CanTransport open_socketcan(std::string_view iface);     ///< throws CanEndpointError
CanTransport open_unix_seqpacket(std::string_view path); ///< throws CanEndpointError

class CanEndpoint {
public:
  struct Counters {
    std::uint64_t received = 0;  ///< frames handed to the handler
    std::uint64_t filtered = 0;  ///< frames dropped by the user-space filter
    std::uint64_t malformed = 0; ///< messages that were not one 16-byte can_frame
    std::uint64_t sent = 0;
    std::uint64_t tx_dropped = 0; ///< send queue full (like a controller's full mailbox)
  };
  using FrameHandler = std::function<void(TimeNs arrival, const CanFrame& frame)>;
  using ErrorHandler = std::function<void(const std::string& cause)>;

  CanEndpoint(boost::asio::io_context& io, std::string name, CanTransport transport);
  ~CanEndpoint();
  CanEndpoint(const CanEndpoint&) = delete;
  CanEndpoint& operator=(const CanEndpoint&) = delete;

  /// Only frames matching one of these reach the handler (empty = all standard frames).
  void set_filters(std::vector<CanFilter> filters);
  /// Starts receiving; `on_error` is called once when the bus goes away (EOF, error).
  void start(FrameHandler on_frame, ErrorHandler on_error);
  /// Queues the frame; never blocks.
  void send(const CanFrame& frame);
  void close();

  const std::string& name() const { return name_; }
  const Counters& counters() const { return counters_; }
  /// Frames waiting for the socket (a sender that must not drop frames waits on this).
  std::size_t queued() const { return tx_.size(); }
  bool is_open() const { return socket_.is_open(); }

private:
  void read_more();
  void deliver(std::size_t n, TimeNs arrival);
  void write_next();
  bool accepts(const CanFrame& frame) const;
  void fail(const std::string& cause);

  std::string name_;
  boost::asio::posix::stream_descriptor socket_;
  void (*kernel_filter_)(int, std::span<const CanFilter>, const std::string&);
  std::vector<CanFilter> filters_;
  FrameHandler on_frame_;
  ErrorHandler on_error_;
  std::array<std::uint8_t, 80> rx_{}; ///< larger than a frame, so oversize messages show
  std::deque<std::array<std::uint8_t, protocol::kLinuxCanFrameSize>> tx_;
  bool writing_ = false;
  std::shared_ptr<int> life_ = std::make_shared<int>(0);
  Counters counters_;
};

/// Opens "socketcan:IFACE" or "unix:PATH"; throws CanEndpointError naming the endpoint.
std::unique_ptr<CanEndpoint> open_can_endpoint(boost::asio::io_context& io, std::string_view spec);

} // namespace fastrack::balancer
