// fastrack vcan PATH — serve a unix: CAN bus (wire.md §2): a SOCK_SEQPACKET socket at
// PATH where every frame one client writes reaches all the others. For tests and
// replay on machines without SocketCAN (or without the rights to create vcan0).
#include "subcommand.hpp"

#include <fastrack/replay/virtual_can_bus.hpp>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>

#include <csignal>
#include <iostream>
#include <memory>
#include <string>

namespace fastrack::tools {
namespace {

std::function<int()> setup(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  app.add_option("PATH", *path, "socket path to serve (clients use unix:PATH)")->required();
  app.add_flag("-q,--quiet", *quiet, "no summary on exit");
  return [path, quiet] {
    boost::asio::io_context io;
    replay::VirtualCanBus bus(io, *path);
    boost::asio::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&io](const boost::system::error_code&, int) { io.stop(); });
    if (!*quiet) {
      std::cerr << "vcan: serving unix:" << *path << "\n";
    }
    io.run();
    if (!*quiet) {
      const auto& c = bus.counters();
      std::cerr << "vcan: " << c.clients << " clients, " << c.frames << " frames, " << c.deliveries
                << " deliveries, " << c.dropped << " dropped, " << c.malformed << " malformed\n";
    }
    return 0; // ~VirtualCanBus unlinks PATH
  };
}

const RegisterSubcommand reg{"vcan", "serve a unix: CAN bus (SOCK_SEQPACKET) at PATH", setup};

} // namespace
} // namespace fastrack::tools
