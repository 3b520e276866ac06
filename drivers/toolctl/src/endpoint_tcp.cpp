// Modbus TCP: `tcp://HOST:PORT[?unit=N]`, HOST a name, IPv4 or [IPv6].
#include "endpoint_text.hpp"
#include "transport.hpp"

#include <cerrno>
#include <stdexcept>
#include <string>

namespace fastrack::toolctl::detail {

Endpoint parse_tcp(std::string_view text, std::size_t offset, EndpointUse use) {
  Endpoint endpoint;
  endpoint.transport = Transport::Tcp;
  endpoint.text = std::string(text);

  const std::size_t query = text.find('?', offset);
  const std::string_view authority = text.substr(
      offset, query == std::string_view::npos ? std::string_view::npos : query - offset);
  std::size_t colon = 0;
  if (!authority.empty() && authority.front() == '[') {
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos) {
      throw EndpointError(text, offset, "IPv6 host opened with '[' has no ']'");
    }
    endpoint.host = std::string(authority.substr(1, close - 1));
    colon = close + 1;
    if (colon >= authority.size() || authority[colon] != ':') {
      throw EndpointError(text, offset + colon, "expected ':PORT' after the host");
    }
  } else {
    colon = authority.rfind(':');
    if (colon == std::string_view::npos) {
      throw EndpointError(text, offset + authority.size(), "expected HOST:PORT, no ':PORT' found");
    }
    endpoint.host = std::string(authority.substr(0, colon));
  }
  if (endpoint.host.empty()) {
    throw EndpointError(text, offset, "host is empty");
  }
  const int min_port = use == EndpointUse::Listen ? 0 : 1;
  endpoint.port = parse_int_field(text, authority.substr(colon + 1), offset + colon + 1, "port",
                                  min_port, 65535);

  if (query != std::string_view::npos) {
    for (const QueryItem& item : split_query(text, query + 1)) {
      if (item.key == "unit") {
        endpoint.unit = parse_int_field(text, item.value, item.value_offset, "unit", 0, 255);
      } else {
        throw EndpointError(text, item.key_offset,
                            "unknown key \"" + std::string(item.key) + "\" (tcp knows: unit)");
      }
    }
  }
  return endpoint;
}

ModbusContext new_tcp_context(const Endpoint& endpoint) {
  const std::string port = std::to_string(endpoint.port);
  ModbusContext ctx(modbus_new_tcp_pi(endpoint.host.c_str(), port.c_str()));
  if (!ctx) {
    throw std::runtime_error("modbus_new_tcp_pi(" + endpoint.host + ", " + port +
                             "): " + modbus_error_text(errno));
  }
  return ctx;
}

} // namespace fastrack::toolctl::detail
