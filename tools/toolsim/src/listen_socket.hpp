// The listening TCP socket of the simulated controllers (internal): the Modbus server
// (tool_simulator.cpp, whose first socket libmodbus opens) and the Open Protocol server
// (op_server.cpp) both listen on it again, on the same port, when the controller comes
// back on the network.
#pragma once

#include <cstdint>
#include <string>
#include <sys/socket.h>

namespace fastrack::toolsim {

struct ListenSocket {
  int fd = -1;            ///< -1 on failure
  std::uint16_t port = 0; ///< the port bound (the one asked for, or the kernel's choice for 0)
  sockaddr_storage address{};
  socklen_t address_length = 0;
  std::string error; ///< strerror of the failed call, when fd is -1
};

/// socket, SO_REUSEADDR, bind to `address`, listen with `backlog`; the bound address read back.
ListenSocket listen_tcp(const sockaddr* address, socklen_t length, int backlog);

/// The address and port `fd` is bound to (an already listening socket).
ListenSocket bound_address(int fd);

} // namespace fastrack::toolsim
