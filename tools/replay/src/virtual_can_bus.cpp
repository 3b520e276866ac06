#include <fastrack/replay/virtual_can_bus.hpp>

#include <boost/asio/generic/basic_endpoint.hpp>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <sys/socket.h>
#include <sys/un.h>
#include <system_error>
#include <unistd.h>

namespace fastrack::replay {
namespace {

// Frames waiting for one slow client; beyond this they are dropped for that client
// only (a CAN controller's receive overflow), so one stalled reader cannot stop the bus.
constexpr std::size_t kMaxQueued = 4096;

sockaddr_un unix_address(const std::filesystem::path& path) {
  sockaddr_un address{};
  const std::string text = path.string();
  if (text.size() >= sizeof address.sun_path) {
    throw std::runtime_error("vcan " + text + ": path longer than " +
                             std::to_string(sizeof address.sun_path - 1) + " bytes");
  }
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, text.data(), text.size());
  return address;
}

// A socket file left by a bus that died is replaced; a live bus or a regular file is not.
void clear_stale_socket(const std::filesystem::path& path, const sockaddr_un& address) {
  std::error_code ec;
  const auto status = std::filesystem::symlink_status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    return;
  }
  if (!std::filesystem::is_socket(status)) {
    throw std::runtime_error("vcan " + path.string() + ": exists and is not a socket");
  }
  const int probe = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  const bool live = probe >= 0 && ::connect(probe, reinterpret_cast<const sockaddr*>(&address),
                                            sizeof address) == 0;
  if (probe >= 0) {
    ::close(probe);
  }
  if (live) {
    throw std::runtime_error("vcan " + path.string() + ": another bus is serving this path");
  }
  std::filesystem::remove(path, ec);
}

} // namespace

VirtualCanBus::VirtualCanBus(boost::asio::io_context& io, std::filesystem::path path)
    : path_(std::move(path))
    , io_(io)
    , acceptor_(io) {
  const sockaddr_un address = unix_address(path_);
  clear_stale_socket(path_, address);
  const boost::asio::generic::basic_endpoint<Protocol> endpoint(&address, sizeof address);
  boost::system::error_code ec;
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec) {
    acceptor_.bind(endpoint, ec);
  }
  if (!ec) {
    acceptor_.listen(boost::asio::socket_base::max_listen_connections, ec);
  }
  if (ec) {
    throw std::runtime_error("vcan " + path_.string() + ": " + ec.message());
  }
  accept_next();
}

VirtualCanBus::~VirtualCanBus() {
  boost::system::error_code ec;
  acceptor_.close(ec);
  for (const auto& client : clients_) {
    client->socket.close(ec);
  }
  clients_.clear();
  life_.reset();
  std::error_code fs_ec;
  std::filesystem::remove(path_, fs_ec);
}

void VirtualCanBus::accept_next() {
  acceptor_.async_accept([this, alive = std::weak_ptr<int>(life_)](
                             const boost::system::error_code& ec, Protocol::socket socket) {
    if (alive.expired() || !acceptor_.is_open()) {
      return;
    }
    if (!ec) {
      ++counters_.clients;
      boost::system::error_code release_ec;
      const int fd = socket.release(release_ec);
      if (release_ec) {
        accept_next();
        return;
      }
      auto client = std::make_shared<Client>(io_, fd);
      clients_.push_back(client);
      read_from(client);
    }
    accept_next();
  });
}

void VirtualCanBus::read_from(const ClientRef& client) {
  client->socket.async_read_some(
      boost::asio::buffer(client->rx),
      [this, alive = std::weak_ptr<int>(life_),
       weak = std::weak_ptr<Client>(client)](const boost::system::error_code& ec, std::size_t n) {
        const auto self = weak.lock();
        if (alive.expired() || !self) {
          return;
        }
        if (ec || n == 0) {
          drop(self); // the client hung up (EOF) or failed
          return;
        }
        // This message, then whatever else is waiting (one wake-up per burst).
        for (;;) {
          if (n != 16) {
            ++counters_.malformed;
          } else {
            std::array<std::uint8_t, 16> frame{};
            std::memcpy(frame.data(), self->rx.data(), frame.size());
            ++counters_.frames;
            forward(*self, frame);
          }
          const auto more =
              ::recv(self->socket.native_handle(), self->rx.data(), self->rx.size(), MSG_DONTWAIT);
          if (more <= 0) {
            break; // EAGAIN, or EOF / error: the next read reports it
          }
          n = static_cast<std::size_t>(more);
        }
        read_from(self);
      });
}

void VirtualCanBus::forward(const Client& from, const std::array<std::uint8_t, 16>& frame) {
  for (const auto& client : clients_) {
    if (client.get() == &from || !client->socket.is_open()) {
      continue;
    }
    if (client->tx.size() >= kMaxQueued) {
      ++counters_.dropped;
      continue;
    }
    client->tx.push_back(frame);
    ++counters_.deliveries;
    if (!client->writing) {
      write_to(client);
    }
  }
}

// Non-blocking sends while the client's socket takes them, then one wait for room.
void VirtualCanBus::write_to(const ClientRef& client) {
  while (!client->tx.empty()) {
    const auto n = ::send(client->socket.native_handle(), client->tx.front().data(), 16,
                          MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
      break;
    }
    if (n < 0) {
      // Not dropped here (forward() is iterating the clients): closing cancels its
      // read, whose handler drops it.
      boost::system::error_code ec;
      client->socket.close(ec);
      client->tx.clear();
      client->writing = false;
      return;
    }
    client->tx.pop_front();
  }
  if (client->tx.empty()) {
    client->writing = false;
    return;
  }
  client->writing = true;
  client->socket.async_wait(
      boost::asio::posix::stream_descriptor::wait_write,
      [this, alive = std::weak_ptr<int>(life_),
       weak = std::weak_ptr<Client>(client)](const boost::system::error_code& ec) {
        const auto self = weak.lock();
        if (alive.expired() || !self) {
          return;
        }
        if (ec) {
          drop(self);
          return;
        }
        write_to(self);
      });
}

void VirtualCanBus::drop(const ClientRef& client) {
  boost::system::error_code ec;
  client->socket.close(ec);
  clients_.remove(client);
}

} // namespace fastrack::replay
