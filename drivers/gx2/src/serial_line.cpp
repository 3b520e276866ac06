#include <fastrack/gx2/serial_line.hpp>

#include <boost/system/system_error.hpp>

#include <cerrno>
#include <linux/serial.h>
#include <sys/ioctl.h>
#include <termios.h>

namespace fastrack::gx2 {

void configure_serial_line(boost::asio::serial_port& port, const std::string& name, int baud) {
  using boost::asio::serial_port_base;
  boost::system::error_code ec;
  // Boost maps the rates termios knows (B115200, B230400, B460800, B921600, ...);
  // any other value fails here with EINVAL, which names the port below.
  port.set_option(serial_port_base::baud_rate(static_cast<unsigned>(baud)), ec);
  if (!ec) {
    port.set_option(serial_port_base::character_size(8), ec);
  }
  if (!ec) {
    port.set_option(serial_port_base::parity(serial_port_base::parity::none), ec);
  }
  if (!ec) {
    port.set_option(serial_port_base::stop_bits(serial_port_base::stop_bits::one), ec);
  }
  if (!ec) {
    port.set_option(serial_port_base::flow_control(serial_port_base::flow_control::none), ec);
  }
  if (ec) {
    throw boost::system::system_error(ec, name + ": cannot set " + std::to_string(baud) + " 8N1");
  }
}

bool try_low_latency(boost::asio::serial_port& port) {
  serial_struct serial{};
  const int fd = port.native_handle();
  if (::ioctl(fd, TIOCGSERIAL, &serial) != 0) {
    return false; // ENOTTY on a pseudo-terminal: the flag is an optimisation only
  }
  serial.flags = static_cast<int>(static_cast<unsigned>(serial.flags) | ASYNC_LOW_LATENCY);
  return ::ioctl(fd, TIOCSSERIAL, &serial) == 0;
}

void flush_input(boost::asio::serial_port& port) {
  ::tcflush(port.native_handle(), TCIFLUSH);
}

} // namespace fastrack::gx2
