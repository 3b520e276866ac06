#include "op_link.hpp"

#include <fastrack/core/host_clock.hpp>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace fastrack::toolctl::detail {

namespace {

int poll_ms(TimeNs deadline) {
  const TimeNs left = deadline - host_clock::now();
  if (left <= 0) {
    return 0;
  }
  // Deadlines are host-clock (session) time; poll waits in real time.
  const auto real = host_clock::to_real(left);
  return static_cast<int>(std::clamp<std::int64_t>(real.count() / 1000000 + 1, 1, 60000));
}

} // namespace

OpLink::OpLink(Endpoint endpoint, int station, int spindle, double send_timeout_ms)
    : endpoint_(std::move(endpoint))
    , station_(station)
    , spindle_(spindle)
    , send_timeout_ms_(std::max(1, static_cast<int>(send_timeout_ms))) {}

OpLink::~OpLink() {
  close();
}

void OpLink::fail(const std::string& what, int error_number) {
  const std::string text =
      what + " on " + endpoint_.text +
      (error_number != 0 ? std::string(": ") + std::strerror(error_number) : std::string());
  close();
  throw LinkError(text, error_number);
}

void OpLink::close() {
  if (fd_ != -1) {
    ::close(fd_);
    fd_ = -1;
  }
  framer_.reset();
  link_level_ = false;
}

void OpLink::connect() {
  close();
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(endpoint_.port);
  const int rc = ::getaddrinfo(endpoint_.host.c_str(), port.c_str(), &hints, &found);
  if (rc != 0) {
    throw LinkError(
        "resolving " + endpoint_.host + " for " + endpoint_.text + ": " + ::gai_strerror(rc), 0);
  }
  int error_number = 0;
  for (addrinfo* a = found; a != nullptr && fd_ == -1; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd == -1) {
      error_number = errno;
      continue;
    }
    if (::connect(fd, a->ai_addr, a->ai_addrlen) != 0 && errno != EINPROGRESS) {
      error_number = errno;
      ::close(fd);
      continue;
    }
    pollfd p{fd, POLLOUT, 0};
    const int n = ::poll(&p, 1, send_timeout_ms_);
    int so_error = n == 1 ? 0 : ETIMEDOUT;
    socklen_t len = sizeof so_error;
    if (n == 1) {
      ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &so_error, &len);
    }
    if (so_error != 0) {
      error_number = so_error;
      ::close(fd);
      continue;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    // Data the controller has not acknowledged within the send timeout drops the connection:
    // a controller switched off mid-cycle is seen within that time of the next send.
    const unsigned timeout = static_cast<unsigned>(send_timeout_ms_);
    ::setsockopt(fd, IPPROTO_TCP, TCP_USER_TIMEOUT, &timeout, sizeof timeout);
    fd_ = fd;
  }
  ::freeaddrinfo(found);
  if (fd_ == -1) {
    throw LinkError("connect to " + endpoint_.text + ": " + std::strerror(error_number),
                    error_number);
  }
  link_level_ = false;
  framer_.reset();
}

void OpLink::set_link_level(bool on) {
  link_level_ = on;
  tx_sequence_ = 0;
  rx_expected_ = 1;
  rx_last_ = 0;
  rx_last_mid_ = 0;
}

void OpLink::write_all(const std::string& bytes, int mid) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n == -1 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd p{fd_, POLLOUT, 0};
      if (::poll(&p, 1, send_timeout_ms_) == 1 && (p.revents & POLLOUT) != 0) {
        continue;
      }
      fail("sending MID " + op_digits(mid, 4) + ": the controller takes no data", ETIMEDOUT);
    }
    if (n == -1 && errno == EINTR) {
      continue;
    }
    fail("sending MID " + op_digits(mid, 4), errno);
  }
  last_sent_ = host_clock::now();
}

void OpLink::send(OpMessage& m) {
  if (fd_ == -1) {
    throw LinkError("sending MID " + op_digits(m.header.mid, 4) + " on " + endpoint_.text +
                        ": not connected",
                    ENOTCONN);
  }
  m.header.station = station_;
  m.header.spindle = spindle_;
  const bool ack = m.header.mid == mid::kLinkAck || m.header.mid == mid::kLinkError;
  if (link_level_ && !ack && m.header.sequence == 0) {
    tx_sequence_ = next_sequence(tx_sequence_);
    m.header.sequence = tx_sequence_;
  }
  write_all(encode(m), m.header.mid);
}

void OpLink::check_sequence(OpMessage& m, std::vector<OpMessage>& out) {
  if (!link_level_ || m.header.mid == mid::kLinkAck || m.header.mid == mid::kLinkError) {
    out.push_back(std::move(m));
    return;
  }
  const int seq = m.header.sequence;
  OpMessage reply;
  if (seq == rx_expected_) {
    reply = op::link_ack(m.header.mid);
    rx_last_ = seq;
    rx_last_mid_ = m.header.mid;
    rx_expected_ = next_sequence(seq);
    out.push_back(m);
  } else if (seq == rx_last_ && m.header.mid == rx_last_mid_) {
    reply = op::link_ack(m.header.mid); // a repeat: the same ack, no application action
  } else {
    reply = op::link_error(m.header.mid, link_error::kSequence);
  }
  reply.header.sequence = next_sequence(seq);
  send(reply);
}

std::vector<OpMessage> OpLink::receive(TimeNs deadline, int wake_fd) {
  std::vector<OpMessage> out;
  if (fd_ == -1) {
    throw LinkError("receiving on " + endpoint_.text + ": not connected", ENOTCONN);
  }
  pollfd fds[2] = {{fd_, POLLIN, 0}, {wake_fd, POLLIN, 0}};
  const int n = ::poll(fds, wake_fd >= 0 ? 2 : 1, poll_ms(deadline));
  if (n == -1 && errno != EINTR) {
    fail("poll", errno);
  }
  if (n <= 0) {
    return out;
  }
  if (wake_fd >= 0 && (fds[1].revents & POLLIN) != 0) {
    std::uint64_t count = 0;
    [[maybe_unused]] const auto drained = ::read(wake_fd, &count, sizeof count);
  }
  if ((fds[0].revents & (POLLIN | POLLHUP | POLLERR)) == 0) {
    return out;
  }
  std::array<char, 4096> buffer{};
  const ssize_t got = ::recv(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT);
  if (got == 0) {
    fail("the controller closed the connection", 0);
  }
  if (got < 0) {
    if (errno == EAGAIN || errno == EINTR) {
      return out;
    }
    fail("receiving", errno);
  }
  framer_.feed(std::string_view(buffer.data(), static_cast<std::size_t>(got)));
  try {
    while (auto m = framer_.next()) {
      check_sequence(*m, out);
    }
  } catch (const OpFormatError& e) {
    fail(std::string("framing lost (") + e.what() + ")", EPROTO);
  }
  return out;
}

} // namespace fastrack::toolctl::detail
