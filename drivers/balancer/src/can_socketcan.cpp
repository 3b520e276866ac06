// socketcan:IFACE — a PF_CAN raw socket bound to the interface; the node-id filters
// run in the kernel (CAN_RAW_FILTER), so the process only wakes for its own frames.
#include <fastrack/balancer/can_endpoint.hpp>

#include <cerrno>
#include <cstring>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>
#include <vector>

namespace fastrack::balancer {
namespace {

std::string errno_text(const std::string& what) {
  return what + ": " + std::strerror(errno);
}

void install_kernel_filters(int fd, std::span<const CanFilter> filters, const std::string& name) {
  std::vector<can_filter> table;
  table.reserve(filters.size());
  for (const CanFilter& f : filters) {
    // Standard data frames only: the EFF and RTR flags take part in the comparison.
    table.push_back(
        can_filter{f.id & CAN_SFF_MASK, (f.mask & CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG});
  }
  const auto size = static_cast<socklen_t>(table.size() * sizeof(can_filter));
  // An empty table (size 0) means "receive nothing" to the kernel; no filters = all.
  if (table.empty()) {
    can_filter all{0, 0};
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, &all, sizeof all) != 0) {
      throw CanEndpointError(errno_text(name + ": setsockopt(CAN_RAW_FILTER)"));
    }
    return;
  }
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, table.data(), size) != 0) {
    throw CanEndpointError(errno_text(name + ": setsockopt(CAN_RAW_FILTER)"));
  }
}

} // namespace

CanTransport open_socketcan(std::string_view iface) {
  const std::string name = "socketcan:" + std::string(iface);
  if (iface.size() >= IFNAMSIZ) {
    throw CanEndpointError(name + ": interface name longer than " + std::to_string(IFNAMSIZ - 1) +
                           " characters");
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    // EAFNOSUPPORT on a kernel without CAN (no can.ko / can-raw.ko): say so plainly.
    throw CanEndpointError(errno_text(name + ": socket(PF_CAN, SOCK_RAW, CAN_RAW)") +
                           (errno == EAFNOSUPPORT
                                ? " (this kernel has no SocketCAN; use unix:PATH with "
                                  "`fastrack vcan PATH` for tests and replay)"
                                : ""));
  }
  ifreq request{};
  std::memcpy(request.ifr_name, iface.data(), iface.size());
  if (::ioctl(fd, SIOCGIFINDEX, &request) != 0) {
    const std::string text = errno_text(name + ": no such CAN interface (SIOCGIFINDEX)");
    ::close(fd);
    throw CanEndpointError(text);
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = request.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    const std::string text = errno_text(name + ": bind");
    ::close(fd);
    throw CanEndpointError(text);
  }
  return CanTransport{fd, &install_kernel_filters};
}

} // namespace fastrack::balancer
