#include "listen_socket.hpp"

#include <cerrno>
#include <cstring>
#include <netinet/in.h>
#include <unistd.h>

namespace fastrack::toolsim {

ListenSocket bound_address(int fd) {
  ListenSocket s;
  s.fd = fd;
  s.address_length = sizeof s.address;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&s.address), &s.address_length) == 0) {
    s.port = s.address.ss_family == AF_INET6
                 ? ntohs(reinterpret_cast<const sockaddr_in6*>(&s.address)->sin6_port)
                 : ntohs(reinterpret_cast<const sockaddr_in*>(&s.address)->sin_port);
  }
  return s;
}

ListenSocket listen_tcp(const sockaddr* address, socklen_t length, int backlog) {
  const int fd = ::socket(address->sa_family, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd == -1) {
    ListenSocket failed;
    failed.error = std::strerror(errno);
    return failed;
  }
  // The port of a controller just switched off may still hold connections in TIME_WAIT.
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(fd, address, length) != 0 || ::listen(fd, backlog) != 0) {
    ListenSocket failed;
    failed.error = std::strerror(errno);
    ::close(fd);
    return failed;
  }
  return bound_address(fd);
}

} // namespace fastrack::toolsim
