// unix:PATH — an AF_UNIX SOCK_SEQPACKET socket connected to a bus server such as
// `fastrack vcan PATH`: every message is exactly one 16-byte struct can_frame, so the
// core reads it exactly as it reads a PF_CAN raw socket. Filters run in user space.
#include <fastrack/balancer/can_endpoint.hpp>

#include <cerrno>
#include <cstring>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace fastrack::balancer {

CanTransport open_unix_seqpacket(std::string_view path) {
  const std::string name = "unix:" + std::string(path);
  sockaddr_un address{};
  if (path.size() >= sizeof address.sun_path) {
    throw CanEndpointError(name + ": path longer than " +
                           std::to_string(sizeof address.sun_path - 1) + " bytes");
  }
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.data(), path.size());
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    throw CanEndpointError(name + ": socket: " + std::strerror(errno));
  }
  // connect() on AF_UNIX completes at once (or fails: ENOENT, ECONNREFUSED).
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const std::string text = name + ": connect: " + std::strerror(errno) +
                             (errno == ENOENT || errno == ECONNREFUSED
                                  ? " (is `fastrack vcan " + std::string(path) + "` running?)"
                                  : "");
    ::close(fd);
    throw CanEndpointError(text);
  }
  return CanTransport{fd, nullptr};
}

} // namespace fastrack::balancer
