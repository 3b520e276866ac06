// Serial-port set-up for the 3DM-GX2: 8N1 at the station's baud, raw, and the
// optional tweaks a USB adapter takes but a pseudo-terminal refuses (wire.md §1).
#pragma once

#include <boost/asio/serial_port.hpp>

#include <string>

namespace fastrack::gx2 {

/// Sets baud and 8N1 without flow control. Throws boost::system::system_error naming
/// the port when the line refuses the setting (an unsupported baud, for one).
void configure_serial_line(boost::asio::serial_port& port, const std::string& name, int baud);

/// Requests the low-latency mode of USB serial adapters (TIOCSSERIAL). Optional: a
/// pseudo-terminal answers ENOTTY. Returns true when the port accepted it.
bool try_low_latency(boost::asio::serial_port& port);

/// Drops bytes received but not yet read (tcflush TCIFLUSH); non-blocking.
void flush_input(boost::asio::serial_port& port);

} // namespace fastrack::gx2
