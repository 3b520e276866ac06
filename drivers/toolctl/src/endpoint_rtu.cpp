// Modbus RTU: `rtu:/dev/ttyS1?baud=19200&parity=N&unit=1` (optional data=7|8, stop=1|2).
#include "endpoint_text.hpp"
#include "transport.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <stdexcept>
#include <string>

namespace fastrack::toolctl::detail {

namespace {
// Standard termios speeds up to 921600 baud. libmodbus maps a speed it does not know to
// 9600 with only a debug message, so an unusual speed is refused here instead.
constexpr std::array<int, 16> kBauds{110,   300,   600,    1200,   2400,   4800,   9600,   19200,
                                     38400, 57600, 115200, 230400, 460800, 500000, 576000, 921600};
} // namespace

Endpoint parse_rtu(std::string_view text, std::size_t offset) {
  Endpoint endpoint;
  endpoint.transport = Transport::Rtu;
  endpoint.text = std::string(text);

  const std::size_t query = text.find('?', offset);
  endpoint.device = std::string(text.substr(
      offset, query == std::string_view::npos ? std::string_view::npos : query - offset));
  if (endpoint.device.empty() || endpoint.device.front() != '/') {
    throw EndpointError(text, offset, "expected the absolute path of a serial port after rtu:");
  }
  if (query == std::string_view::npos) {
    return endpoint;
  }
  for (const QueryItem& item : split_query(text, query + 1)) {
    if (item.key == "baud") {
      endpoint.baud = parse_int_field(text, item.value, item.value_offset, "baud", 1, 4000000);
      if (std::find(kBauds.begin(), kBauds.end(), endpoint.baud) == kBauds.end()) {
        throw EndpointError(text, item.value_offset,
                            "baud " + std::string(item.value) + " is not a standard serial speed");
      }
    } else if (item.key == "parity") {
      if (item.value != "N" && item.value != "E" && item.value != "O") {
        throw EndpointError(text, item.value_offset,
                            "parity \"" + std::string(item.value) + "\" is not N, E or O");
      }
      endpoint.parity = item.value.front();
    } else if (item.key == "data") {
      endpoint.data_bits = parse_int_field(text, item.value, item.value_offset, "data", 7, 8);
    } else if (item.key == "stop") {
      endpoint.stop_bits = parse_int_field(text, item.value, item.value_offset, "stop", 1, 2);
    } else if (item.key == "unit") {
      endpoint.unit = parse_int_field(text, item.value, item.value_offset, "unit", 1, 247);
    } else {
      throw EndpointError(text, item.key_offset,
                          "unknown key \"" + std::string(item.key) +
                              "\" (rtu knows: baud, parity, data, stop, unit)");
    }
  }
  return endpoint;
}

ModbusContext new_rtu_context(const Endpoint& endpoint) {
  ModbusContext ctx(modbus_new_rtu(endpoint.device.c_str(), endpoint.baud, endpoint.parity,
                                   endpoint.data_bits, endpoint.stop_bits));
  if (!ctx) {
    throw std::runtime_error("modbus_new_rtu(" + endpoint.device +
                             "): " + modbus_error_text(errno));
  }
  return ctx;
}

} // namespace fastrack::toolctl::detail
