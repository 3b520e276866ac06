// A CAN bus served on an AF_UNIX SOCK_SEQPACKET socket (wire.md §2, `unix:` endpoints):
// every message is one 16-byte struct can_frame, and every frame one client writes is
// delivered to all the others (not back to the sender, like SocketCAN without
// CAN_RAW_RECV_OWN_MSGS). What `fastrack vcan PATH` runs.
#pragma once

#include <boost/asio/basic_socket_acceptor.hpp>
#include <boost/asio/generic/seq_packet_protocol.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>

#include <array>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <list>
#include <memory>

namespace fastrack::replay {

class VirtualCanBus {
public:
  struct Counters {
    std::uint64_t clients = 0;    ///< connections accepted
    std::uint64_t frames = 0;     ///< frames received from clients
    std::uint64_t deliveries = 0; ///< frames queued to other clients
    std::uint64_t dropped = 0;    ///< not delivered: that client's queue was full
    std::uint64_t malformed = 0;  ///< messages that were not 16 bytes (dropped)
  };

  /// Binds and listens at `path`. A stale socket file nobody serves is replaced; a
  /// path another bus is serving, or any other file, is an error (std::runtime_error).
  VirtualCanBus(boost::asio::io_context& io, std::filesystem::path path);
  /// Closes every connection and removes the socket file.
  ~VirtualCanBus();
  VirtualCanBus(const VirtualCanBus&) = delete;
  VirtualCanBus& operator=(const VirtualCanBus&) = delete;

  const Counters& counters() const { return counters_; }
  std::size_t connected() const { return clients_.size(); }
  const std::filesystem::path& path() const { return path_; }

private:
  using Protocol = boost::asio::generic::seq_packet_protocol;
  struct Client {
    // The accepted socket's descriptor: read() returns one message, 0 at hang-up.
    Client(boost::asio::io_context& io, int fd)
        : socket(io, fd) {}
    boost::asio::posix::stream_descriptor socket;
    std::array<std::uint8_t, 80> rx{};
    std::deque<std::array<std::uint8_t, 16>> tx;
    bool writing = false;
  };
  using ClientRef = std::shared_ptr<Client>;

  void accept_next();
  void read_from(const ClientRef& client);
  void forward(const Client& from, const std::array<std::uint8_t, 16>& frame);
  void write_to(const ClientRef& client);
  void drop(const ClientRef& client);

  std::filesystem::path path_;
  boost::asio::io_context& io_;
  boost::asio::basic_socket_acceptor<Protocol> acceptor_;
  std::list<ClientRef> clients_;
  std::shared_ptr<int> life_ = std::make_shared<int>(0);
  Counters counters_;
};

} // namespace fastrack::replay
